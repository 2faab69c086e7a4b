#[relations::relation_form("undefined_name.rel")]
pub struct UndefinedName;

fn main() {}
