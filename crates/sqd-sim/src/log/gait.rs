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
    values: Vec<f64>,
}

impl GaitRow {
    /// The simulator's fields followed by `extra` (duplicates of simulator fields are dropped).
    pub fn new(extra: &[String]) -> Self {
        let mut names: Vec<String> = SIM_GAIT_FIELDS.iter().map(|s| (*s).to_owned()).collect();
        for e in extra {
            if !names.contains(e) {
                names.push(e.clone());
            }
        }
        let values = vec![f64::NAN; names.len()];
        Self { names, values }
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

    /// The current row as JSON, `t` in s. Non-finite values are written as `null`.
    pub fn to_json(&self, t: f64) -> String {
        let mut s = String::with_capacity(24 * (self.names.len() + 1));
        let _ = write!(s, r#"{{"t":{t}"#);
        for (n, v) in self.names.iter().zip(&self.values) {
            if v.is_finite() {
                let _ = write!(s, r#","{n}":{v}"#);
            } else {
                let _ = write!(s, r#","{n}":null"#);
            }
        }
        s.push('}');
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_valid_json_with_every_field() {
        let mut row = GaitRow::new(&["speed".into(), "zmp_x".into()]);
        assert_eq!(row.names().len(), SIM_GAIT_FIELDS.len() + 1);
        row.set(0, 0.125);
        row.set(row.index("speed").unwrap(), 1e-7);
        let v: serde_json::Value = serde_json::from_str(&row.to_json(0.002)).unwrap();
        assert_eq!(v["t"], 0.002);
        assert_eq!(v["zmp_x"], 0.125);
        assert_eq!(v["speed"], 1e-7);
        assert!(v["com_x"].is_null());
        let schema: serde_json::Value = serde_json::from_str(&row.json_schema()).unwrap();
        assert!(schema["properties"]["speed"].is_object());
    }
}
