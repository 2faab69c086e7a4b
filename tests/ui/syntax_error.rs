#[relations::relation_form("syntax_error.rel")]
pub struct SyntaxError;

fn main() {}
