#[relations::relation_form("unknown_function.rel")]
pub struct UnknownFunction;

fn main() {}
