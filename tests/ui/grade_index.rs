#[relations::relation_form("grade_index.rel")]
pub struct GradeIndex;

fn main() {}
