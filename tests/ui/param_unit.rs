#[relations::relation_form("param_unit.rel")]
pub struct ParamUnit;

fn main() {}
