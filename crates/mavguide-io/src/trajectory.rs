//! DESIGN.md's `--trajectory FILE.csv`: one row per simulation step.

use crate::InputError;
use mavguide_sim::Sample;
use std::io::Write;
use std::path::Path;

/// The header row; the first seven columns are DESIGN.md's, the rest are extensions.
pub const HEADER: &str = "t_s,east_m,north_m,heading_deg,yaw_rate_cmd_rps,yaw_rate_rps,state,target_east_m,target_north_m,obstacle";

/// Writes `samples` to `path` as CSV.
pub fn write_trajectory_csv(path: &Path, samples: &[Sample]) -> Result<(), InputError> {
    let io = |source| InputError::Io {
        path: path.to_owned(),
        source,
    };
    let file = std::fs::File::create(path).map_err(io)?;
    let mut w = std::io::BufWriter::new(file);
    writeln!(w, "{HEADER}").map_err(io)?;
    for s in samples {
        let obstacle = s.processing.map(|id| id.0.to_string()).unwrap_or_default();
        writeln!(
            w,
            "{:.3},{:.6},{:.6},{:.6},{:.6},{:.6},{},{:.6},{:.6},{}",
            s.t_s,
            s.position.east,
            s.position.north,
            s.heading.degrees(),
            s.yaw_rate_cmd.rps(),
            s.yaw_rate.rps(),
            s.state.name(),
            s.target.east,
            s.target.north,
            obstacle
        )
        .map_err(io)?;
    }
    w.flush().map_err(io)
}
