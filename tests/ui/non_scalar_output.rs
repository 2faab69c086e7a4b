#[relations::relation_form("non_scalar_output.rel")]
pub struct NonScalarOutput;

fn main() {}
