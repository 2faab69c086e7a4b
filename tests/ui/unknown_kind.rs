#[relations::relation_form("unknown_kind.rel")]
pub struct UnknownKind;

fn main() {}
