//! `std_msgs/msg/String` in ROS 2 CDR (little endian): the only form Foxglove's URDF
//! layer accepts `/robot_description` in from a topic.

/// Schema name of the message.
pub const STRING_SCHEMA_NAME: &str = "std_msgs/msg/String";
/// Schema encoding.
pub const STRING_SCHEMA_ENCODING: &str = "ros2msg";
/// Schema text (ros2msg).
pub const STRING_SCHEMA: &str = "string data";

/// Encodes `text` as a CDR `std_msgs/msg/String`: the 4-byte encapsulation header
/// (CDR_LE), the u32 length including the terminating NUL, the bytes, the NUL.
pub fn encode_string(text: &str) -> Vec<u8> {
    let mut out = Vec::with_capacity(text.len() + 9);
    out.extend_from_slice(&[0x00, 0x01, 0x00, 0x00]);
    out.extend_from_slice(&((text.len() + 1) as u32).to_le_bytes());
    out.extend_from_slice(text.as_bytes());
    out.push(0);
    out
}

/// Decodes what [`encode_string`] wrote; `None` if malformed.
pub fn decode_string(data: &[u8]) -> Option<String> {
    let len = u32::from_le_bytes(data.get(4..8)?.try_into().ok()?) as usize;
    let bytes = data.get(8..8 + len.checked_sub(1)?)?;
    String::from_utf8(bytes.to_vec()).ok()
}

#[cfg(test)]
mod tests {
    #[test]
    fn round_trip_and_layout() {
        let e = super::encode_string("ab");
        assert_eq!(e, [0, 1, 0, 0, 3, 0, 0, 0, b'a', b'b', 0]);
        assert_eq!(super::decode_string(&e).as_deref(), Some("ab"));
        assert_eq!(super::decode_string(&e[..6]), None);
    }
}
