#[relations::relation_form("zero_operation.rel")]
pub struct ZeroOperation;

fn main() {}
