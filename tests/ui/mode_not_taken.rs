#[relations::relation_form("mode_not_taken.rel")]
pub struct ModeNotTaken;

fn main() {}
