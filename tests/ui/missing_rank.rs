#[relations::relation_form("missing_rank.rel")]
pub struct MissingRank;

fn main() {}
