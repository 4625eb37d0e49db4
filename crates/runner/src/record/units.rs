//! The unit of each log column, in the order of [`super::csv_header`] (written into the Parquet schema's
//! metadata, and what `docs/` lists for `log.csv`).

/// The units of the columns before the torques (`CSV_HEAD`), in order. `1`: dimensionless; `bool`: 0/1
/// flag; `enum`: a name (`stance`: left, right or double).
const HEAD_UNITS: [&str; 19] = [
    "s", "m", "m", "m", "m/s", "m/s", "m/s", "m", "1/s^2", "m^2", "m^4", "m", "m", "m", "enum",
    "bool", "bool", "N", "N",
];

/// The units of the columns after the torques (`CSV_TAIL`), in order.
const TAIL_UNITS: [&str; 39] = [
    "m", "rad", "rad", "m", "m", "m", // task errors
    "m", "m", "m", // swing target
    "rad", "rad", "rad", "rad", // torso rpy, plan heading
    "bool", "us", "us", // replan, wall times
    "m/s^2", "1", "bool", "m/s",
    "1", // zddot_des, eta, height_limited, zdot_des, height_authority
    "m", "m", "m", "rad", "rad", "rad", "m/s", "m/s", "m/s", // base (true)
    "m", "m", "m", "rad", "rad", "rad", "m/s", "m/s", "m/s", // base (estimated)
];

/// `(column, unit)` for every column of the log of a robot with `joints` actuated joints, in column order
/// (torques in `N*m`).
pub fn column_units<S: AsRef<str>>(joints: &[S]) -> Vec<(String, &'static str)> {
    let header = super::csv_header(joints);
    let units = HEAD_UNITS
        .iter()
        .copied()
        .chain(std::iter::repeat_n("N*m", joints.len()))
        .chain(TAIL_UNITS.iter().copied());
    header.split(',').map(str::to_owned).zip(units).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every column has a unit: as many units as columns, for the paper's robot and an eight-joint one.
    #[test]
    fn every_column_has_a_unit() {
        for n in [6, 8] {
            let joints: Vec<String> = (0..n).map(|k| format!("j{k}")).collect();
            let cols = super::super::csv_header(&joints).split(',').count();
            let units = column_units(&joints);
            assert_eq!(units.len(), cols);
            assert_eq!(HEAD_UNITS.len() + n + TAIL_UNITS.len(), cols);
            let unit = |c: &str| units.iter().find(|u| u.0 == c).map(|u| u.1);
            assert_eq!(unit("t"), Some("s"));
            assert_eq!(unit("fz_right"), Some("N"));
            assert_eq!(unit("tau_j0"), Some("N*m"));
            assert_eq!(unit("err_com_z"), Some("m"));
            assert_eq!(unit("controller_us"), Some("us"));
            assert_eq!(unit("base_est_vz"), Some("m/s"));
        }
    }
}
