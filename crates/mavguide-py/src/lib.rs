//! mavguide from Python: the extension module `mavguide._mavguide` behind the `mavguide`
//! package (`python/`, `docs/python.md`). It exposes the library, not the command line: maps,
//! scenarios built from the scenario file's own fields, flights, batches, pictures and reports,
//! each computed by the same library calls the CLI makes, so the numbers are the CLI's.
//!
//! The Python layer (`python/mavguide/__init__.py`) merges keyword arguments into scenario
//! tables, turns the CSV records into numpy arrays and DataFrames, and writes the bytes this
//! module returns; this crate touches no file except through `mavguide-io` and `mavguide-maps`.

mod agent;
mod batch;
mod errors;
mod flight;
mod gym;
mod map;

use pyo3::prelude::*;

#[pymodule]
fn _mavguide(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<map::World>()?;
    m.add_class::<flight::Flight>()?;
    m.add_class::<gym::FlightEnvs>()?;
    m.add_class::<agent::Observation>()?;
    m.add_function(wrap_pyfunction!(flight::read_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(flight::fly, m)?)?;
    m.add_function(wrap_pyfunction!(batch::batch, m)?)?;
    m.add_function(wrap_pyfunction!(batch::compare, m)?)?;
    m.add_function(wrap_pyfunction!(batch::max_threads, m)?)?;
    Ok(())
}
