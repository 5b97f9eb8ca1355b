//! Serde helpers that write an `f32` as the `f64` holding the same value, so a JSON file
//! restores to the same bits (with serde_json's `float_roundtrip`, the f64 parses back exactly
//! and its conversion to f32 is exact; parsing an f32's shortest decimal through f64 can round
//! twice). Any other decimal, as a person writes it (`0.4`), is read as the f32 nearest to it.

/// One `f32`.
pub mod scalar {
    use serde::{Deserialize, Deserializer, Serializer};

    /// Writes the value as an f64.
    pub fn serialize<S: Serializer>(v: &f32, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_f64(f64::from(*v))
    }

    /// Reads a number as the f32 nearest to it (exactly the saved f32 for a written file).
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
        let v = f64::deserialize(d)?;
        narrow(v).map_err(serde::de::Error::custom)
    }

    /// The f32 equal to `v` when there is one (every value this program writes); otherwise
    /// the f32 nearest to the decimal `v` was parsed from. That decimal is recovered as `v`'s
    /// shortest round-trip form, which is the text itself for up to 15 significant digits, and
    /// parsed as an f32 directly: rounding it through the f64 could round twice.
    pub(crate) fn narrow(v: f64) -> Result<f32, String> {
        #[allow(clippy::cast_possible_truncation)] // compared with v just below
        let f = v as f32;
        if f64::from(f) == v {
            return Ok(f);
        }
        let nearest: f32 = format!("{v:e}").parse().map_err(|e| format!("{v}: {e}"))?;
        if nearest.is_finite() {
            Ok(nearest)
        } else {
            Err(format!("{v} is outside the f32 range"))
        }
    }
}

/// A fixed-size array of `f32`.
pub mod array {
    use serde::ser::SerializeTuple;
    use serde::{Deserialize, Deserializer, Serializer};

    /// Writes each value as an f64.
    pub fn serialize<S: Serializer, const N: usize>(v: &[f32; N], s: S) -> Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(N)?;
        for x in v {
            t.serialize_element(&f64::from(*x))?;
        }
        t.end()
    }

    /// Reads N numbers, each as the f32 nearest to it.
    pub fn deserialize<'de, D: Deserializer<'de>, const N: usize>(
        d: D,
    ) -> Result<[f32; N], D::Error> {
        let v: Vec<f64> = Vec::deserialize(d)?;
        if v.len() != N {
            return Err(serde::de::Error::custom(format!(
                "expected {N} numbers, found {}",
                v.len()
            )));
        }
        let mut out = [0.0f32; N];
        for (o, x) in out.iter_mut().zip(v) {
            *o = super::scalar::narrow(x).map_err(serde::de::Error::custom)?;
        }
        Ok(out)
    }
}

/// An optional `f32` (`null` when absent).
pub mod optional {
    use serde::{Deserialize, Deserializer, Serializer};

    /// Writes the value as an f64, or `null`.
    pub fn serialize<S: Serializer>(v: &Option<f32>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(v) => s.serialize_some(&f64::from(*v)),
            None => s.serialize_none(),
        }
    }

    /// Reads `null` or a number, as the f32 nearest to it.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f32>, D::Error> {
        Option::<f64>::deserialize(d)?
            .map(|v| super::scalar::narrow(v).map_err(serde::de::Error::custom))
            .transpose()
    }
}

#[cfg(test)]
mod tests {
    use super::scalar::narrow;

    #[test]
    fn written_values_are_exact_and_decimals_round_to_nearest() {
        for f in [0.4f32, 0.1, 1.0 / 3.0, 1e-30, f32::MAX, -0.512, 0.0] {
            assert_eq!(narrow(f64::from(f)).unwrap().to_bits(), f.to_bits());
        }
        for text in [
            "0.4",
            "0.1",
            "0.512",
            "12.25",
            "1e-7",
            "0.30000001192092896",
        ] {
            let v: f64 = text.parse().unwrap();
            let want: f32 = text.parse().unwrap();
            assert_eq!(narrow(v).unwrap().to_bits(), want.to_bits(), "{text}");
        }
        // Every decimal of up to 7 digits after the point in 0..2 and a spread of magnitudes:
        // the same f32 as parsing the text as an f32 directly.
        for k in (0..20_000_000u64).step_by(997) {
            for exp in [-12i32, -3, 0, 5] {
                let text = format!("{}.{:07}e{exp}", k / 10_000_000, k % 10_000_000);
                let v: f64 = text.parse().unwrap();
                let want: f32 = text.parse().unwrap();
                assert_eq!(narrow(v).unwrap().to_bits(), want.to_bits(), "{text}");
            }
        }
        assert!(narrow(1e300).is_err());
    }
}
