#[relations::relation_form("wrong_rank.rel")]
pub struct WrongRank;

fn main() {}
