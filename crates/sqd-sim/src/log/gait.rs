//! The `/sqd/gait` channel: one JSON object of named scalars per control cycle, for plots.
//!
//! The field set is fixed when the log is created: the simulator's own fields
//! ([`SIM_GAIT_FIELDS`]) followed by the ones the caller declares (the walk adds
//! e.g. `zmp_ref_x`, `speed`, `k`, `iterations`). A JSON schema listing every
//! field as a number (or null when unset / non-finite) is stored with the channel,
//! so Foxglove's plot panel offers the fields by name (`/sqd/gait.zmp_x`).

use std::fmt::Write as _;

/// Fields the simulator fills every cycle (SI units: m, m/s, N; contact 0/1).
pub const SIM_GAIT_FIELDS: [&str; 17] = [
    "zmp_x",
    "zmp_y",
    "com_x",
    "com_y",
    "com_z",
    "com_vx",
    "com_vy",
    "com_vz",
    "fz_left",
    "fz_right",
    "cop_left_x",
    "cop_left_y",
    "cop_right_x",
    "cop_right_y",
    "contact_left",
    "contact_right",
    "n_saturated",
];

/// Schema name of the channel.
pub const GAIT_SCHEMA_NAME: &str = "sqd.Gait";

/// The named scalars of one log, and their current values.
#[derive(Clone, Debug)]
pub struct GaitRow {
    names: Vec<String>,
    /// `,"name":` for every field, made once: a row is written every control cycle.
    keys: Vec<String>,
    values: Vec<f64>,
}

impl GaitRow {
    /// The simulator's fields followed by `extra` (distinct names, none of the
    /// simulator's: `LogWriter::create` refuses the others).
    pub fn new(extra: &[String]) -> Self {
        let mut names: Vec<String> = SIM_GAIT_FIELDS.iter().map(|s| (*s).to_owned()).collect();
        names.extend_from_slice(extra);
        let keys = names.iter().map(|n| format!(r#","{n}":"#)).collect();
        let values = vec![f64::NAN; names.len()];
        Self {
            names,
            keys,
            values,
        }
    }

    /// Field names, in column order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Column of field `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Sets column `i` (ignored when out of range).
    pub fn set(&mut self, i: usize, value: f64) {
        if let Some(v) = self.values.get_mut(i) {
            *v = value;
        }
    }

    /// The JSON schema (draft 2020-12) of the rows.
    pub fn json_schema(&self) -> String {
        let mut s = String::from(
            r#"{"$schema":"https://json-schema.org/draft/2020-12/schema","title":"sqd.Gait","type":"object","properties":{"t":{"type":"number","description":"simulation time, s"}"#,
        );
        for n in &self.names {
            let _ = write!(s, r#","{n}":{{"type":["number","null"]}}"#);
        }
        s.push_str("}}");
        s
    }

    /// Appends the current row as JSON to `out`, `t` in s. Numbers are written in the
    /// shortest form that reads back to the same f64 (zmij, as serde_json writes them:
    /// a fifth of the cost of `Display` through `write!`); non-finite values as `null`.
    pub fn write_json(&self, t: f64, out: &mut Vec<u8>) {
        let mut number = zmij::Buffer::new();
        let mut put = |out: &mut Vec<u8>, v: f64| {
            if v.is_finite() {
                out.extend_from_slice(number.format_finite(v).as_bytes());
            } else {
                out.extend_from_slice(b"null");
            }
        };
        out.extend_from_slice(br#"{"t":"#);
        put(out, t);
        for (k, &v) in self.keys.iter().zip(&self.values) {
            out.extend_from_slice(k.as_bytes());
            put(out, v);
        }
        out.push(b'}');
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_valid_json_with_every_field() {
        let mut row = GaitRow::new(&["speed".into()]);
        assert_eq!(row.names().len(), SIM_GAIT_FIELDS.len() + 1);
        row.set(0, 0.125);
        row.set(row.index("speed").unwrap(), 1e-7);
        let mut json = Vec::new();
        row.write_json(0.002, &mut json);
        let v: serde_json::Value = serde_json::from_slice(&json).unwrap();
        assert_eq!(v["t"], 0.002);
        assert_eq!(v["zmp_x"], 0.125);
        assert_eq!(v["speed"], 1e-7);
        assert!(v["com_x"].is_null());
        let schema: serde_json::Value = serde_json::from_str(&row.json_schema()).unwrap();
        assert!(schema["properties"]["speed"].is_object());
    }

    /// Every finite f64 is written so that a JSON parser (serde_json with exact
    /// float parsing) reads back the same bits; infinities become null.
    #[test]
    fn numbers_read_back_bit_for_bit() {
        let values = [
            1.0,
            -0.0,
            0.1 + 0.2,
            -123456.789e-300,
            f64::MIN_POSITIVE,
            5e-324,
            1e300,
            f64::MAX,
            2.0f64.powi(60),
            f64::INFINITY,
        ];
        let names: Vec<String> = (0..values.len()).map(|i| format!("v{i}")).collect();
        let mut row = GaitRow::new(&names);
        for (i, &v) in values.iter().enumerate() {
            row.set(SIM_GAIT_FIELDS.len() + i, v);
        }
        let mut json = Vec::new();
        row.write_json(-1.5, &mut json);
        let parsed: serde_json::Value = serde_json::from_slice(&json).unwrap();
        assert_eq!(parsed["t"].as_f64(), Some(-1.5));
        for (n, v) in names.iter().zip(values) {
            match parsed[n].as_f64() {
                Some(x) => assert_eq!(x.to_bits(), v.to_bits(), "{n}: {v} read back as {x}"),
                None => assert!(!v.is_finite() && parsed[n].is_null(), "{n}"),
            }
        }
    }
}
