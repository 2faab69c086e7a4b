mod forms {
    relations::relation_forms!("duplicate_signature");
}

fn main() {}
