//! The target's motion: `get_t_ang.m` generalised from two track points to any number.

use crate::{err, ScenarioError};
use mavguide_core::Vec2;

/// Where the target is over time.
#[derive(Clone, Debug, PartialEq)]
pub enum TargetTrack {
    /// A stationary target.
    Fixed(Vec2),
    /// Track points `(t_s, position)` in increasing time: the target moves linearly between
    /// consecutive points and is held at the first before it and at the last after it.
    Track(Vec<(f64, Vec2)>),
}

impl TargetTrack {
    /// The target's position at `t_s`.
    pub fn position_at(&self, t_s: f64) -> Vec2 {
        match self {
            TargetTrack::Fixed(p) => *p,
            TargetTrack::Track(pts) => {
                let Some(&(t0, p0)) = pts.first() else {
                    return Vec2::default();
                };
                if t_s <= t0 {
                    return p0;
                }
                for w in pts.windows(2) {
                    let ((ta, pa), (tb, pb)) = (w[0], w[1]);
                    if t_s <= tb {
                        // get_t_ang.m: scale = (t - ti)/(tf - ti), clamped to [0, 1].
                        let scale = ((t_s - ta) / (tb - ta)).clamp(0.0, 1.0);
                        return (pb - pa) * scale + pa;
                    }
                }
                pts[pts.len() - 1].1
            }
        }
    }

    /// Every point the target visits at a track point.
    pub fn points(&self) -> impl Iterator<Item = Vec2> + '_ {
        let v: Vec<Vec2> = match self {
            TargetTrack::Fixed(p) => vec![*p],
            TargetTrack::Track(pts) => pts.iter().map(|&(_, p)| p).collect(),
        };
        v.into_iter()
    }

    pub(crate) fn check(&self) -> Result<(), ScenarioError> {
        if let TargetTrack::Track(pts) = self {
            if pts.is_empty() {
                return Err(err("target.track", "needs at least one point"));
            }
            if let Some((i, _)) = pts.iter().enumerate().find(|(_, (t, _))| !t.is_finite()) {
                return Err(err(
                    "target.track",
                    format!("point {i} has a non-finite time"),
                ));
            }
            for (i, w) in pts.windows(2).enumerate() {
                if w[1].0 <= w[0].0 {
                    return Err(err(
                        "target.track",
                        format!(
                            "times must increase: point {} at {} s follows {} s",
                            i + 1,
                            w[1].0,
                            w[0].0
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_between_points_and_held_outside() {
        // set_environment.m: Tdata = [200 0 0; 300 0 50] (north, east, t).
        let track = TargetTrack::Track(vec![
            (0.0, Vec2::new(0.0, 200.0)),
            (50.0, Vec2::new(0.0, 300.0)),
        ]);
        assert_eq!(track.position_at(-1.0), Vec2::new(0.0, 200.0));
        assert_eq!(track.position_at(25.0), Vec2::new(0.0, 250.0));
        assert_eq!(track.position_at(80.0), Vec2::new(0.0, 300.0));
        assert!(track.check().is_ok());
        let bad = TargetTrack::Track(vec![(5.0, Vec2::default()), (5.0, Vec2::default())]);
        assert!(bad.check().is_err());
    }
}
