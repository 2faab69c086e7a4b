#[relations::relation_form("not_null.rel")]
pub struct NotNull;

fn main() {}
