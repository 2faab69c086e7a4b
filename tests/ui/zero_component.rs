#[relations::relation_form("zero_component.rel")]
pub struct ZeroComponent;

fn main() {}
