#[relations::relation_form("unknown_blade.rel")]
pub struct UnknownBlade;

fn main() {}
