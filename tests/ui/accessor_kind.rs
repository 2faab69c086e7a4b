#[relations::relation_form("accessor_kind.rel")]
pub struct AccessorKind;

fn main() {}
