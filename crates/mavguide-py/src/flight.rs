//! One flight: a scenario table (the scenario file's fields) built by `mavguide-io`, flown by
//! `mavguide-scenario` as `mavguide run` flies it, and its records (run JSON, trajectory CSV,
//! picture, HTML report) made by the crates that make the CLI's.

use crate::errors::{check_window, error, guarded, Kind};
use crate::map::World;
use mavguide_io::{RunReport, ScenarioBuild, ScenarioFile};
use mavguide_maps::LoadedMap;
use mavguide_sim::FlightResult;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use std::path::PathBuf;
use std::sync::Arc;

/// Reads a scenario file as a table of the fields it gives (a relative `map` resolved against
/// the file's folder), for keyword arguments to override field by field.
#[pyfunction]
pub fn read_scenario(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyAny>> {
    guarded(|| {
        let file = ScenarioFile::read(&path).map_err(|e| error(Kind::Scenario, e))?;
        pythonize::pythonize(py, &file).map_err(|e| error(Kind::Internal, e))
    })
}

/// The scenario file `table` describes; `origin` names it in errors.
pub(crate) fn scenario_file(table: &Bound<'_, PyAny>, origin: &str) -> PyResult<ScenarioFile> {
    pythonize::depythonize::<ScenarioFile>(table)
        .map_err(|e| error(Kind::Scenario, format!("{origin}: {e}")))
}

/// The map a scenario flies over: `world` if given, else its `map` file read as `--map` is.
pub(crate) fn map_of(world: Option<&World>, built: &ScenarioBuild) -> PyResult<Arc<LoadedMap>> {
    match world {
        Some(w) => Ok(Arc::clone(&w.map)),
        None => World::read(built.map.clone()).map(|w| w.map),
    }
}

/// Flies the scenario `table` (over `world`, or over its `map` file), every step recorded;
/// with `agent` (a Python guidance, docs/python.md) flying in the place of the scenario's mode.
#[pyfunction]
#[pyo3(signature = (table, origin, world=None, agent=None))]
pub fn fly(
    py: Python<'_>,
    table: &Bound<'_, PyAny>,
    origin: String,
    world: Option<&Bound<'_, World>>,
    agent: Option<&Bound<'_, PyAny>>,
) -> PyResult<Flight> {
    guarded(|| {
        let mut file = scenario_file(table, &origin)?;
        if agent.is_some() {
            crate::agent::for_agent(&mut file);
        }
        let mut built = file.build(&origin).map_err(|e| error(Kind::Scenario, e))?;
        let world = world.map(|w| w.get());
        let map = map_of(world, &built)?;
        built.scenario.sim.record_trajectory = true;
        let flown = match agent {
            None => py.detach(|| mavguide_scenario::fly(&map.world, &built.scenario)),
            Some(agent) => {
                let prepared = built
                    .scenario
                    .prepare_agent()
                    .map_err(|e| error(Kind::Scenario, format!("{origin}: {e}")))?;
                let mut agent = crate::agent::agent_for(agent, &prepared, &origin)?;
                agent.start()?;
                let flown = prepared.fly_with(&map.world, &mut agent);
                agent.finish()?;
                flown
            }
        };
        let result = flown.map_err(|e| error(Kind::Scenario, format!("{origin}: {e}")))?;
        Ok(Flight {
            result,
            built,
            map,
            origin,
            by_agent: agent.is_some(),
        })
    })
}

/// A flown scenario and what it was flown over.
#[pyclass(module = "mavguide._mavguide", frozen)]
pub struct Flight {
    result: FlightResult,
    built: ScenarioBuild,
    map: Arc<LoadedMap>,
    origin: String,
    /// Flown by a Python guidance: its records carry no scenario (`mavguide report` could not
    /// re-fly it).
    by_agent: bool,
}

impl Flight {
    /// The scenario the records carry: none for an agent's flight.
    fn recorded(&self) -> Option<&mavguide_io::ScenarioFile> {
        (!self.by_agent).then_some(&self.built.resolved)
    }
}

#[pymethods]
impl Flight {
    /// The run JSON (`mavguide run --json`'s object) as Python values.
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        guarded(|| {
            let report = RunReport::new(&self.result, self.recorded());
            pythonize::pythonize(py, &report).map_err(|e| error(Kind::Internal, e))
        })
    }

    /// The trajectory CSV's columns (`mavguide run --trajectory`), by name: the numbers as the
    /// CSV writes them, each column a float64 array whose buffer is handed to numpy without
    /// a copy (an empty cell is NaN), or a list of its cells for a column of text (`text`
    /// names them; a column some cell of which is not a number is text too).
    fn trajectory_columns<'py>(
        &self,
        py: Python<'py>,
        text: Vec<String>,
    ) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        guarded(|| {
            let columns =
                py.detach(|| mavguide_io::trajectory_columns(&self.result, self.recorded(), &text));
            let out = pyo3::types::PyDict::new(py);
            for (name, column) in columns {
                match column {
                    mavguide_io::Column::Numbers(v) => {
                        out.set_item(name, numpy::PyArray1::from_vec(py, v))?
                    }
                    mavguide_io::Column::Text(v) => out.set_item(name, v)?,
                }
            }
            Ok(out)
        })
    }

    /// Writes the trajectory CSV (`mavguide run --trajectory`) to `path`.
    fn write_trajectory_csv(&self, path: PathBuf) -> PyResult<()> {
        guarded(|| {
            mavguide_io::write_trajectory_csv(&path, &self.result, self.recorded())
                .map_err(|e| error(Kind::Output, e))
        })
    }

    /// The picture `mavguide run --plot path` draws (Figure 3.4.6's kind), as bytes in the
    /// format `path`'s extension names.
    #[pyo3(signature = (path, *, size=None, zoom=None, endpoints=false, title=None))]
    fn picture<'py>(
        &self,
        py: Python<'py>,
        path: PathBuf,
        size: Option<(u32, u32)>,
        zoom: Option<(f64, f64, f64, f64)>,
        endpoints: bool,
        title: Option<String>,
    ) -> PyResult<Bound<'py, PyBytes>> {
        guarded(|| {
            let format = picture_format(&path)?;
            check_window("zoom", zoom)?;
            let mut opts = mavguide_plot::PlotOptions::default();
            if let Some(size) = size {
                check_size(size)?;
                opts.size_px = size;
            }
            opts.zoom = zoom;
            opts.show_endpoints = endpoints;
            opts.title = title;
            let view = mavguide_plot::FlightView::of(&self.result, &self.built.scenario.target);
            let bytes = py
                .detach(|| mavguide_plot::map_flight(&self.map.world, &view, &opts, format))
                .map_err(|e| error(Kind::Input, format!("{}: {e}", path.display())))?;
            Ok(PyBytes::new(py, &bytes))
        })
    }

    /// The HTML report `mavguide run --report` writes.
    fn html_report(&self) -> PyResult<String> {
        guarded(|| {
            let view = mavguide_report::RunView {
                result: &self.result,
                target: &self.built.scenario.target,
                sensor_range_m: self.built.scenario.sensor.range_m(),
                title: format!("mavguide run: {}", self.origin),
            };
            Ok(mavguide_report::run_report(&self.map.world, &view))
        })
    }

    /// The map flown over.
    fn world(&self) -> World {
        World {
            map: Arc::clone(&self.map),
            source: self.built.map.clone(),
        }
    }

    /// True for a flight flown by a Python guidance.
    #[getter]
    fn by_agent(&self) -> bool {
        self.by_agent
    }
}

/// The picture format `path`'s extension names, refused with the CLI's message otherwise.
pub(crate) fn picture_format(path: &std::path::Path) -> PyResult<mavguide_plot::Format> {
    mavguide_plot::Format::from_path(path).ok_or_else(|| {
        error(
            Kind::Input,
            format!("{}: the picture must be .svg or .png", path.display()),
        )
    })
}

/// A picture's size as the CLI's `--size` takes it: 16 to 10000 pixels a side.
fn check_size((w, h): (u32, u32)) -> PyResult<()> {
    match [w, h].into_iter().find(|v| !(16..=10_000).contains(v)) {
        Some(v) => Err(error(
            Kind::Input,
            format!("size: `{v}` is not a size between 16 and 10000 pixels"),
        )),
        None => Ok(()),
    }
}
