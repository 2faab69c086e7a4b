#[relations::relation_form("param_bound.rel")]
pub struct ParamBound;

fn main() {}
