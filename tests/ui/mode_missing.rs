#[relations::relation_form("mode_missing.rel")]
pub struct ModeMissing;

fn main() {}
