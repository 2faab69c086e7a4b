#[relations::relation_form("progress_to.rel")]
pub struct ProgressTo;

fn main() {}
