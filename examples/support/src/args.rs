//! Command-line values shared by the examples: one spelling of each refusal.

/// The spatial dimension ν from its argument: 1, 2 or 3, or a message naming the choices.
pub fn dimension(v: &str) -> Result<usize, String> {
    match v {
        "1" => Ok(1),
        "2" => Ok(2),
        "3" => Ok(3),
        _ => Err(format!("unknown dimension '{v}': choose 1, 2 or 3")),
    }
}
