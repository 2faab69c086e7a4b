#[relations::relation_form("predicate_range.rel")]
pub struct PredicateRange;

fn main() {}
