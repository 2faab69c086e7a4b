#[relations::relation_form("unknown_relation_type.rel")]
pub struct UnknownRelationType;

fn main() {}
