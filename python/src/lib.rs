//! `vivpeak` for Python: the library's study API on NumPy arrays (PyO3, abi3 for CPython
//! ≥ 3.9), built by `pip install ./python` (maturin).
//!
//! Conventions as in the library: SI units; amplitudes A = y/D; H1* D-based; Sc =
//! 4π m ξ0/(ρ B D); the damping level of a steady amplitude Sc·B/(2πD) (Eq. 11). Results
//! never hold a NaN: a peak is 0 without VIV and `inf` for unbounded growth, and a quantity
//! without a value in a row is masked (NumPy masked arrays). Bad input raises `ValueError`
//! with the command line's message, the file or key replaced by the argument's name; NaN
//! and infinite inputs are refused. Long calls release the GIL and use every core (rayon;
//! `RAYON_NUM_THREADS` or `VIVPEAK_THREADS` limit the threads).

mod bridge;
mod convert;
mod family;
mod identify;
mod jobs;
mod models;

use pyo3::prelude::*;

pyo3::create_exception!(
    vivpeak,
    VivpeakWarning,
    pyo3::exceptions::PyUserWarning,
    "What the command line prints as `warning:` (fits below their data, ill-determined parameters, extrapolations, unsettled records)."
);

/// Starts the rayon pool with `RAYON_NUM_THREADS` threads, else `VIVPEAK_THREADS` (the
/// command line's older name), else one per core: as the command line does.
fn threads_from_env() {
    let n = std::env::var("RAYON_NUM_THREADS")
        .or_else(|_| std::env::var("VIVPEAK_THREADS"))
        .ok()
        .and_then(|v| v.trim().parse::<usize>().ok())
        .filter(|&n| n > 0);
    if let Some(n) = n {
        // Fails only if the pool already exists (another extension built it): then it stays.
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global();
    }
}

/// The extension module `vivpeak._vivpeak`, re-exported by the package `vivpeak`.
#[pymodule]
fn _vivpeak(m: &Bound<'_, PyModule>) -> PyResult<()> {
    threads_from_env();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("VivpeakWarning", m.py().get_type::<VivpeakWarning>())?;
    m.add_class::<models::PyEnvelope>()?;
    m.add_class::<models::PyVanDerPol>()?;
    m.add_class::<family::PyFamily>()?;
    m.add_function(wrap_pyfunction!(jobs::run, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(models::fit_envelope, m)?)?;
    m.add_function(wrap_pyfunction!(models::fit_van_der_pol, m)?)?;
    m.add_function(wrap_pyfunction!(models::damping_level, m)?)?;
    m.add_function(wrap_pyfunction!(models::scruton_number, m)?)?;
    m.add_function(wrap_pyfunction!(bridge::mode_peak, m)?)?;
    m.add_function(wrap_pyfunction!(bridge::girder_modes, m)?)?;
    m.add_function(wrap_pyfunction!(identify::identify, m)?)?;
    Ok(())
}
