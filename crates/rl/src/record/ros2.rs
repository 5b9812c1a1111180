//! The one ROS 2 message the recordings carry: the URDF as a `std_msgs/msg/String`, the form
//! Rerun (and Foxglove's URDF layer) look for on a `robot_description` topic.

/// ROS 2 type name.
pub const STRING_SCHEMA_NAME: &str = "std_msgs/msg/String";
/// Its message definition (`ros2msg` encoding).
pub const STRING_SCHEMA: &str = "string data\n";

/// `s` as a CDR (little-endian, plain) serialised `std_msgs/msg/String`: the 4-byte
/// encapsulation header, then the string's length including its NUL terminator, its bytes and
/// the NUL.
pub fn string_cdr(s: &str) -> Vec<u8> {
    let mut out = Vec::with_capacity(s.len() + 9);
    out.extend_from_slice(&[0x00, 0x01, 0x00, 0x00]);
    out.extend_from_slice(&(s.len() as u32 + 1).to_le_bytes());
    out.extend_from_slice(s.as_bytes());
    out.push(0);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cdr_string_has_header_length_and_terminator() {
        assert_eq!(
            string_cdr("ab"),
            vec![0x00, 0x01, 0x00, 0x00, 3, 0, 0, 0, b'a', b'b', 0]
        );
    }
}
