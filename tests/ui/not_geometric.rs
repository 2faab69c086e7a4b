#[relations::relation_form("not_geometric.rel")]
pub struct NotGeometric;

fn main() {}
