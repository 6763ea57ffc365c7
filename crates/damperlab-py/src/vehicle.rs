//! Vehicle ride: road profiles (`RoadProfile`), vehicles (`Vehicle`: quarter car,
//! 8-DOF truck, or built element by element), modes, frequency response and
//! `ride_simulate` (time integration with every damper model in the loop, run
//! with the GIL released).

use crate::model::DamperModel;
use crate::param::{to_py, ParameterError, SimulationError};
use damperlab_core::vehicle::modal;
use damperlab_core::vehicle::network::{Control, DamperKind, Dof, DofKind, Vehicle as CoreVehicle};
use damperlab_core::vehicle::ride::{self, HarmonicInput, RideOutput, RoadInput};
use damperlab_core::vehicle::road::{
    self, Coherence, Obstacle, ObstacleShape, Profile, RandomRoad, RoadClass, Tracks,
};
use damperlab_core::vehicle::{QuarterCarParams, TruckParams};
use numpy::{Complex64, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::sync::Arc;

fn param_err(path: &str, value: impl Into<String>, rule: &str) -> PyErr {
    let value = value.into();
    ParameterError::new_err((
        format!("{path}: {value} {rule}"),
        path.to_string(),
        value,
        String::new(),
        rule.to_string(),
    ))
}

/// Runs `f` with the GIL released, mapping a panic of the core to an error.
fn detached<T: Send>(py: Python<'_>, f: impl FnOnce() -> Result<T, String> + Send) -> PyResult<T> {
    py.detach(|| {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(f))
            .map_err(|_| {
                "internal error: the core panicked (please report this with the input)".to_string()
            })
            .and_then(|r| r)
    })
    .map_err(SimulationError::new_err)
}

/// A rows x cols float array from rows.
fn matrix<'py>(
    py: Python<'py>,
    rows: &[Vec<f64>],
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = rows.iter().flat_map(|r| r.iter().copied()).collect();
    PyArray1::from_vec(py, flat).reshape([rows.len(), cols])
}

/// A square n x n array from a row-major vector.
fn square<'py>(py: Python<'py>, v: Vec<f64>, rows: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let cols = v.len().checked_div(rows).unwrap_or(0);
    PyArray1::from_vec(py, v).reshape([rows, cols])
}

// ------------------------------------------------------------------ roads

/// Two float arrays.
type ArrayPair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// A road profile: one or two tracks (0 left, 1 right) sampled at increasing
/// distances, with obstacles. Heights between samples are a C1 cubic Hermite
/// interpolant; a single-track profile serves both tracks.
#[pyclass(frozen, module = "damperlab._core")]
pub struct RoadProfile {
    pub inner: Arc<Profile>,
}

fn parse_coherence(
    coherence: Option<&Bound<'_, PyAny>>,
    track_width: Option<f64>,
) -> PyResult<Option<Coherence>> {
    let Some(c) = coherence else {
        return Ok(None);
    };
    if c.is_none() {
        return Ok(None);
    }
    if let Ok(g) = c.extract::<f64>() {
        return Ok(Some(Coherence::Constant(g)));
    }
    let s: String = c.extract().map_err(|_| {
        param_err(
            "road.coherence",
            c.to_string(),
            "must be 'independent', 'identical', 'isotropic' or a number in [0, 1]",
        )
    })?;
    match s.as_str() {
        "independent" => Ok(Some(Coherence::Independent)),
        "identical" => Ok(Some(Coherence::Identical)),
        "isotropic" => match track_width {
            Some(b) => Ok(Some(Coherence::Isotropic { track_width: b })),
            None => Err(param_err(
                "road.track_width",
                "missing",
                "is needed (m) by the isotropic coherence",
            )),
        },
        other => Err(param_err(
            "road.coherence",
            other,
            "must be 'independent', 'identical', 'isotropic' or a number in [0, 1]",
        )),
    }
}

#[pymethods]
impl RoadProfile {
    /// An ISO 8608 random profile from x = 0 to `length` m every `step` m.
    ///
    /// `road_class` is a letter A-H or `G_d(n0)` in m^3; `band` the spatial
    /// frequencies of the harmonics, cycles/m; `coherence` adds a right track:
    /// 'independent', 'identical', 'isotropic' (needs `track_width`, m) or a
    /// constant coherency in [0, 1]. Same seed, same profile bit for bit.
    #[staticmethod]
    #[pyo3(signature = (road_class, length, step, seed, band=(0.011, 2.83), waviness=2.0, coherence=None, track_width=None))]
    #[allow(clippy::too_many_arguments)]
    fn iso8608(
        py: Python<'_>,
        road_class: &Bound<'_, PyAny>,
        length: f64,
        step: f64,
        seed: u64,
        band: (f64, f64),
        waviness: f64,
        coherence: Option<&Bound<'_, PyAny>>,
        track_width: Option<f64>,
    ) -> PyResult<Self> {
        let gd = match road_class.extract::<f64>() {
            Ok(g) => g,
            Err(_) => {
                let s: String = road_class.extract()?;
                RoadClass::from_letter(&s).map_err(to_py)?.gd_n0()
            }
        };
        let mut recipe = RandomRoad::with_gd(gd, length, step, seed).band(band.0, band.1);
        recipe.waviness = waviness;
        recipe.right = parse_coherence(coherence, track_width)?;
        // Validate with the GIL (parameter errors), generate without it.
        recipe.harmonics().map_err(to_py)?;
        let profile = detached(py, move || recipe.generate().map_err(|e| e.to_string()))?;
        Ok(Self {
            inner: Arc::new(profile),
        })
    }

    /// A measured profile: distances `x` (m, strictly increasing) and heights `z`
    /// (m), with an optional right track `z_right`.
    #[staticmethod]
    #[pyo3(signature = (x, z, z_right=None))]
    fn from_arrays(
        x: PyReadonlyArray1<'_, f64>,
        z: PyReadonlyArray1<'_, f64>,
        z_right: Option<PyReadonlyArray1<'_, f64>>,
    ) -> PyResult<Self> {
        let mut tracks = vec![z.as_slice()?.to_vec()];
        if let Some(r) = z_right {
            tracks.push(r.as_slice()?.to_vec());
        }
        let p = Profile::from_arrays(x.as_slice()?.to_vec(), tracks).map_err(to_py)?;
        Ok(Self { inner: Arc::new(p) })
    }

    /// A flat road of `length` m with `n_tracks` (1 or 2), for obstacles.
    #[staticmethod]
    #[pyo3(signature = (length, n_tracks=1))]
    fn flat(length: f64, n_tracks: usize) -> PyResult<Self> {
        Ok(Self {
            inner: Arc::new(Profile::flat(length, n_tracks).map_err(to_py)?),
        })
    }

    /// A copy with an obstacle: `shape` 'bump' or 'pothole' (raised cosine of
    /// `height` m over `length` m from `x_start` m), on `track` 0, 1 or both (None).
    #[pyo3(signature = (shape, x_start, length, height, track=None))]
    fn with_obstacle(
        &self,
        shape: &str,
        x_start: f64,
        length: f64,
        height: f64,
        track: Option<usize>,
    ) -> PyResult<Self> {
        let shape = match shape {
            "bump" => ObstacleShape::Bump,
            "pothole" => ObstacleShape::Pothole,
            other => {
                return Err(param_err(
                    "obstacle.shape",
                    other,
                    "must be 'bump' or 'pothole'",
                ))
            }
        };
        let tracks = match track {
            None => Tracks::Both,
            Some(t @ (0 | 1)) => Tracks::Only(t),
            Some(t) => {
                return Err(param_err(
                    "obstacle.track",
                    t.to_string(),
                    "must be 0, 1 or None",
                ))
            }
        };
        let o = Obstacle::new(shape, x_start, length, height, tracks).map_err(to_py)?;
        Ok(Self {
            inner: Arc::new((*self.inner).clone().with_obstacle(o)),
        })
    }

    /// Number of tracks.
    #[getter]
    fn n_tracks(&self) -> usize {
        self.inner.n_tracks()
    }

    /// Sample distances, m.
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.x())
    }

    /// Heights of a track at the sample distances, obstacles included, m.
    #[pyo3(signature = (track=0))]
    fn z<'py>(&self, py: Python<'py>, track: usize) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.sampled(track))
    }

    /// Height (m) and slope dz/dx of a track at distances `x` (m).
    fn height<'py>(
        &self,
        py: Python<'py>,
        track: usize,
        x: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<ArrayPair<'py>> {
        let (h, s): (Vec<f64>, Vec<f64>) = x
            .as_slice()?
            .iter()
            .map(|&xi| self.inner.height_slope(track, xi))
            .unzip();
        Ok((PyArray1::from_vec(py, h), PyArray1::from_vec(py, s)))
    }

    fn __repr__(&self) -> String {
        let x = self.inner.x();
        format!(
            "RoadProfile(n_tracks={}, samples={}, x={}..{} m, obstacles={})",
            self.inner.n_tracks(),
            x.len(),
            x[0],
            x[x.len() - 1],
            self.inner.obstacles().len()
        )
    }
}

/// ISO 8608 class `letter` (A-H): (geometric mean, lower limit, upper limit) of G_d(n0), m^3.
#[pyfunction]
pub fn iso8608_class(letter: &str) -> PyResult<(f64, f64, f64)> {
    let c = RoadClass::from_letter(letter).map_err(to_py)?;
    let (lo, hi) = c.gd_n0_limits();
    Ok((c.gd_n0(), lo, hi))
}

/// ISO 8608 displacement PSD `gd_n0 (n / 0.1)^-waviness` at spatial frequencies `n`, m^3.
#[pyfunction]
#[pyo3(signature = (gd_n0, n, waviness=2.0))]
pub fn iso8608_psd<'py>(
    py: Python<'py>,
    gd_n0: f64,
    n: PyReadonlyArray1<'py, f64>,
    waviness: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let v = n
        .as_slice()?
        .iter()
        .map(|&ni| road::iso8608_psd(gd_n0, waviness, ni))
        .collect();
    Ok(PyArray1::from_vec(py, v))
}

/// Coherency between two tracks at spatial frequencies `n` (cycles/m) for
/// `coherence` ('independent', 'identical', 'isotropic' with `track_width`, or a number).
#[pyfunction]
#[pyo3(signature = (coherence, n, track_width=None))]
pub fn road_coherence<'py>(
    py: Python<'py>,
    coherence: &Bound<'py, PyAny>,
    n: PyReadonlyArray1<'py, f64>,
    track_width: Option<f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let c = parse_coherence(Some(coherence), track_width)?.unwrap_or(Coherence::Independent);
    Ok(PyArray1::from_vec(
        py,
        n.as_slice()?.iter().map(|&ni| c.value(ni)).collect(),
    ))
}

// ------------------------------------------------------------------ vehicles

/// A damper from Python: a number (linear coefficient, N*s/m), a `DamperModel`,
/// or a dict `{"model": DamperModel, "ratio": 1.0, "control": u or (t, u),
/// "controls": {channel name: u or (t, u)}}` (`controls`: the model's further
/// control channels, e.g. bypass valve commands; or `{"c": coefficient}`).
fn damper_kind(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<DamperKind> {
    if let Ok(c) = obj.extract::<f64>() {
        return Ok(DamperKind::Linear { c });
    }
    if let Ok(m) = obj.cast::<DamperModel>() {
        return Ok(DamperKind::model(m.get().inner.clone()));
    }
    let d = obj.cast::<PyDict>().map_err(|_| {
        param_err(
            path,
            obj.to_string(),
            "must be a damping coefficient (N*s/m), a DamperModel or a dict with 'model'",
        )
    })?;
    if let Some(c) = d.get_item("c")? {
        return Ok(DamperKind::Linear { c: c.extract()? });
    }
    let model = d
        .get_item("model")?
        .ok_or_else(|| param_err(path, "dict", "needs 'model' (a DamperModel) or 'c'"))?;
    let model = model
        .cast::<DamperModel>()
        .map_err(|_| {
            param_err(
                &format!("{path}.model"),
                model.to_string(),
                "must be a DamperModel",
            )
        })?
        .get()
        .inner
        .clone();
    let ratio = match d.get_item("ratio")? {
        Some(r) => r.extract()?,
        None => 1.0,
    };
    let control = match d.get_item("control")? {
        None => Control::Constant(0.0),
        Some(c) if c.is_none() => Control::Constant(0.0),
        Some(c) => control_of(&c, &format!("{path}.control"))?,
    };
    let channels = model.control_channels();
    let mut extra_controls = Vec::new();
    if let Some(given) = d.get_item("controls")? {
        let given = given.cast::<PyDict>().map_err(|_| {
            param_err(
                &format!("{path}.controls"),
                given.to_string(),
                "must be a dict {channel name: u or (t, u)}",
            )
        })?;
        for (key, _) in given.iter() {
            let name: String = key.extract()?;
            if !channels.iter().skip(1).any(|c| c.name == name) {
                let known: Vec<&str> = channels.iter().skip(1).map(|c| c.name.as_str()).collect();
                return Err(param_err(
                    &format!("{path}.controls.{name}"),
                    "",
                    &format!(
                        "is not a further control channel of the {} model (it has: {})",
                        model.kind(),
                        if known.is_empty() {
                            "none".to_string()
                        } else {
                            known.join(", ")
                        }
                    ),
                ));
            }
        }
        for ch in channels.iter().skip(1) {
            extra_controls.push(match given.get_item(&ch.name)? {
                Some(c) => control_of(&c, &format!("{path}.controls.{}", ch.name))?,
                None => Control::Constant(ch.default),
            });
        }
    }
    Ok(DamperKind::Model {
        model,
        ratio,
        control,
        extra_controls,
    })
}

/// A control signal from Python: a number or a pair `(t, u)` of arrays.
fn control_of(c: &Bound<'_, PyAny>, path: &str) -> PyResult<Control> {
    if let Ok(u) = c.extract::<f64>() {
        return Ok(Control::Constant(u));
    }
    let (t, u): (Vec<f64>, Vec<f64>) = c.extract().map_err(|_| {
        param_err(
            path,
            c.to_string(),
            "must be a number or a pair (t, u) of arrays",
        )
    })?;
    Ok(Control::Signal { t, u })
}

fn get_f64(d: &Bound<'_, PyDict>, key: &str, default: f64) -> PyResult<f64> {
    match d.get_item(key)? {
        Some(v) => v
            .extract()
            .map_err(|_| param_err(key, v.to_string(), "must be a number")),
        None => Ok(default),
    }
}

fn get_4(d: &Bound<'_, PyDict>, key: &str, default: [f64; 4]) -> PyResult<[f64; 4]> {
    match d.get_item(key)? {
        Some(v) => {
            if let Ok(x) = v.extract::<f64>() {
                return Ok([x; 4]);
            }
            v.extract::<[f64; 4]>().map_err(|_| {
                param_err(
                    key,
                    v.to_string(),
                    "must be a number or 4 numbers (wheels 1-4)",
                )
            })
        }
        None => Ok(default),
    }
}

/// A vehicle: DOFs, springs, dampers and tyres at lever vectors. Build one with
/// `Vehicle.quarter_car(...)`, `Vehicle.truck_8dof(...)` or `Vehicle.custom(...)`.
#[pyclass(frozen, module = "damperlab._core")]
pub struct Vehicle {
    pub inner: Arc<CoreVehicle>,
}

#[pymethods]
impl Vehicle {
    /// The quarter car (DOFs `sprung`, `unsprung`; damper `damper`; tyre `tyre`).
    #[staticmethod]
    #[pyo3(signature = (m_s, m_u, k_s, k_t, damper, c_t=0.0))]
    fn quarter_car(
        m_s: f64,
        m_u: f64,
        k_s: f64,
        k_t: f64,
        damper: &Bound<'_, PyAny>,
        c_t: f64,
    ) -> PyResult<Self> {
        let p = QuarterCarParams {
            m_s,
            m_u,
            k_s,
            k_t,
            c_t,
            damper: damper_kind(damper, "damper")?,
        };
        Ok(Self {
            inner: Arc::new(p.build().map_err(to_py)?),
        })
    }

    /// The 8-DOF truck of seed 002. `params` overrides the paper's values by key
    /// (`m_c, m_b, i_p, i_r, m_t, k_c, k_s, k_t, c_t, d_f, d_r, l_x, l_y, l_1,
    /// l_2`; the per-wheel keys take a number or four); `dampers` maps `cab`,
    /// `s1`..`s4` to a damper (coefficient, DamperModel or dict); unlisted ones
    /// keep the paper's linear coefficients.
    #[staticmethod]
    #[pyo3(signature = (params=None, dampers=None))]
    fn truck_8dof(
        params: Option<&Bound<'_, PyDict>>,
        dampers: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut p = TruckParams::seed002();
        if let Some(d) = params {
            const KEYS: [&str; 15] = [
                "m_c", "m_b", "i_p", "i_r", "m_t", "k_c", "k_s", "k_t", "c_t", "d_f", "d_r", "l_x",
                "l_y", "l_1", "l_2",
            ];
            for k in d.keys() {
                let k: String = k.extract()?;
                if !KEYS.contains(&k.as_str()) {
                    return Err(param_err(
                        &k,
                        "key",
                        &format!("is not a truck parameter (one of {})", KEYS.join(", ")),
                    ));
                }
            }
            p.m_c = get_f64(d, "m_c", p.m_c)?;
            p.m_b = get_f64(d, "m_b", p.m_b)?;
            p.i_p = get_f64(d, "i_p", p.i_p)?;
            p.i_r = get_f64(d, "i_r", p.i_r)?;
            p.m_t = get_4(d, "m_t", p.m_t)?;
            p.k_c = get_f64(d, "k_c", p.k_c)?;
            p.k_s = get_4(d, "k_s", p.k_s)?;
            p.k_t = get_4(d, "k_t", p.k_t)?;
            p.c_t = get_4(d, "c_t", p.c_t)?;
            p.d_f = get_f64(d, "d_f", p.d_f)?;
            p.d_r = get_f64(d, "d_r", p.d_r)?;
            p.l_x = get_f64(d, "l_x", p.l_x)?;
            p.l_y = get_f64(d, "l_y", p.l_y)?;
            p.l_1 = get_f64(d, "l_1", p.l_1)?;
            p.l_2 = get_f64(d, "l_2", p.l_2)?;
        }
        if let Some(d) = dampers {
            for (k, v) in d.iter() {
                let name: String = k.extract()?;
                let kind = damper_kind(&v, &format!("dampers.{name}"))?;
                match name.as_str() {
                    "cab" => p.cab_damper = kind,
                    "s1" | "s2" | "s3" | "s4" => {
                        let i = name[1..].parse::<usize>().unwrap_or(1) - 1;
                        p.dampers[i] = kind;
                    }
                    other => {
                        return Err(param_err(
                            "dampers",
                            other,
                            "must be one of cab, s1, s2, s3, s4",
                        ))
                    }
                }
            }
        }
        Ok(Self {
            inner: Arc::new(p.build().map_err(to_py)?),
        })
    }

    /// A vehicle built element by element. `dofs`: list of (name, 'translation' |
    /// 'rotation', inertia); `links`: (name, lever, k, c); `dampers`: (name,
    /// lever, damper); `tyres`: (name, dof index, k, c, offset m, track 0|1).
    #[staticmethod]
    #[pyo3(signature = (name, dofs, links, dampers, tyres))]
    fn custom(
        name: &str,
        dofs: Vec<(String, String, f64)>,
        links: Vec<(String, Vec<f64>, f64, f64)>,
        dampers: &Bound<'_, PyList>,
        tyres: Vec<(String, usize, f64, f64, f64, usize)>,
    ) -> PyResult<Self> {
        let dofs = dofs
            .into_iter()
            .map(|(n, kind, inertia)| {
                let kind = match kind.as_str() {
                    "translation" => DofKind::Translation,
                    "rotation" => DofKind::Rotation,
                    other => {
                        return Err(param_err(
                            &format!("{n}.kind"),
                            other,
                            "must be 'translation' or 'rotation'",
                        ))
                    }
                };
                Ok(Dof {
                    name: n,
                    kind,
                    inertia,
                })
            })
            .collect::<PyResult<Vec<_>>>()?;
        let mut v = CoreVehicle::new(name, dofs).map_err(to_py)?;
        for (n, lever, k, c) in links {
            v.add_link(n, lever, k, c).map_err(to_py)?;
        }
        for item in dampers.iter() {
            let (n, lever, d): (String, Vec<f64>, Bound<'_, PyAny>) = item.extract()?;
            let kind = damper_kind(&d, &n)?;
            v.add_damper(n, lever, kind).map_err(to_py)?;
        }
        for (n, dof, k, c, offset, track) in tyres {
            v.add_tyre(n, dof, k, c, offset, track).map_err(to_py)?;
        }
        Ok(Self { inner: Arc::new(v) })
    }

    /// A copy with the damper `name` replaced (coefficient, DamperModel or dict).
    fn with_damper(&self, name: &str, damper: &Bound<'_, PyAny>) -> PyResult<Self> {
        let kind = damper_kind(damper, name)?;
        let mut v = (*self.inner).clone();
        v.set_damper(name, kind).map_err(to_py)?;
        Ok(Self { inner: Arc::new(v) })
    }

    /// Name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name().to_string()
    }

    /// DOF names.
    #[getter]
    fn dof_names(&self) -> Vec<String> {
        self.inner.dofs().iter().map(|d| d.name.clone()).collect()
    }

    /// DOF kinds ('translation' or 'rotation').
    #[getter]
    fn dof_kinds(&self) -> Vec<&'static str> {
        self.inner
            .dofs()
            .iter()
            .map(|d| match d.kind {
                DofKind::Translation => "translation",
                DofKind::Rotation => "rotation",
            })
            .collect()
    }

    /// Damper names.
    #[getter]
    fn damper_names(&self) -> Vec<String> {
        self.inner
            .dampers()
            .iter()
            .map(|d| d.name.clone())
            .collect()
    }

    /// Each damper's kind: 'linear' or the model's kind.
    #[getter]
    fn damper_kinds(&self) -> Vec<String> {
        self.inner
            .dampers()
            .iter()
            .map(|d| match &d.kind {
                DamperKind::Linear { .. } => "linear_coefficient".to_string(),
                DamperKind::Model { model, .. } => model.kind().to_string(),
            })
            .collect()
    }

    /// Link names.
    #[getter]
    fn link_names(&self) -> Vec<String> {
        self.inner.links().iter().map(|d| d.name.clone()).collect()
    }

    /// Tyre names.
    #[getter]
    fn tyre_names(&self) -> Vec<String> {
        self.inner.tyres().iter().map(|d| d.name.clone()).collect()
    }

    /// Largest tyre offset (the wheelbase), m.
    #[getter]
    fn wheelbase(&self) -> f64 {
        self.inner.wheelbase()
    }

    /// Mass matrix M (n x n).
    fn mass_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        square(py, self.inner.mass_matrix(), self.inner.n_dof())
    }

    /// Stiffness matrix K (n x n).
    fn stiffness_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        square(py, self.inner.stiffness_matrix(), self.inner.n_dof())
    }

    /// Damping matrix C (n x n) of the linear parts; model dampers enter with
    /// `c_equiv` (N*s/m at the damper, one per damper) or not at all.
    #[pyo3(signature = (c_equiv=None))]
    fn damping_matrix<'py>(
        &self,
        py: Python<'py>,
        c_equiv: Option<Vec<f64>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let c = match c_equiv {
            Some(c) => self.inner.damping_matrix_with(&c),
            None => self.inner.damping_matrix(),
        };
        square(py, c, self.inner.n_dof())
    }

    /// Road stiffness K_t (n x tyres).
    fn road_stiffness<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        square(py, self.inner.road_stiffness(), self.inner.n_dof())
    }

    /// Road damping C_t (n x tyres).
    fn road_damping<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        square(py, self.inner.road_damping(), self.inner.n_dof())
    }

    /// Undamped modes sorted by frequency: list of dicts with `frequency_Hz`,
    /// `eigenvalue`, `dominant_dof` (name), `dominant_index`, `shape` (dominant
    /// component +1), `mass_normalised`, `energy_fraction`.
    fn modes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let modes =
            modal::modes(&self.inner).map_err(|e| SimulationError::new_err(e.to_string()))?;
        let list = PyList::empty(py);
        for m in modes {
            let d = PyDict::new(py);
            d.set_item("frequency_Hz", m.frequency_hz)?;
            d.set_item("eigenvalue", m.eigenvalue)?;
            d.set_item("dominant_dof", &self.inner.dofs()[m.dominant_dof].name)?;
            d.set_item("dominant_index", m.dominant_dof)?;
            d.set_item("shape", PyArray1::from_vec(py, m.shape))?;
            d.set_item("mass_normalised", PyArray1::from_vec(py, m.mass_normalised))?;
            d.set_item("energy_fraction", PyArray1::from_vec(py, m.energy_fraction))?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// Complex response of every DOF per unit road amplitude under each tyre at
    /// the frequencies `f` (Hz): array (len(f), n, tyres). Linear parts only;
    /// model dampers enter with `c_equiv` (N*s/m, one per damper) or not at all.
    #[pyo3(signature = (f, c_equiv=None))]
    fn frequency_response<'py>(
        &self,
        py: Python<'py>,
        f: PyReadonlyArray1<'py, f64>,
        c_equiv: Option<Vec<f64>>,
    ) -> PyResult<Bound<'py, numpy::PyArray3<Complex64>>> {
        let c = c_equiv.unwrap_or_default();
        let (n, nt) = (self.inner.n_dof(), self.inner.tyres().len());
        let f = f.as_slice()?;
        let mut out = Vec::with_capacity(f.len() * n * nt);
        for &fi in f {
            let h = modal::frequency_response(&self.inner, fi, &c).ok_or_else(|| {
                SimulationError::new_err(format!("the dynamic stiffness is singular at {fi} Hz"))
            })?;
            out.extend(h.into_iter().map(|(re, im)| Complex64::new(re, im)));
        }
        PyArray1::from_vec(py, out).reshape([f.len(), n, nt])
    }

    fn __repr__(&self) -> String {
        format!(
            "Vehicle(name='{}', dofs={}, dampers=[{}], tyres={})",
            self.inner.name(),
            self.inner.n_dof(),
            self.inner
                .dampers()
                .iter()
                .map(|d| d.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            self.inner.tyres().len()
        )
    }
}

// ------------------------------------------------------------------ simulation

fn output_dict<'py>(
    py: Python<'py>,
    v: &CoreVehicle,
    out: RideOutput,
    x0: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let ns = out.t.len();
    let residual = out.energy_residual();
    let d = PyDict::new(py);
    d.set_item("t", PyArray1::from_vec(py, out.t))?;
    d.set_item(
        "dof_names",
        v.dofs().iter().map(|x| x.name.clone()).collect::<Vec<_>>(),
    )?;
    d.set_item(
        "damper_names",
        v.dampers()
            .iter()
            .map(|x| x.name.clone())
            .collect::<Vec<_>>(),
    )?;
    d.set_item(
        "tyre_names",
        v.tyres().iter().map(|x| x.name.clone()).collect::<Vec<_>>(),
    )?;
    d.set_item("displacement", matrix(py, &out.displacement, ns)?)?;
    d.set_item("velocity", matrix(py, &out.velocity, ns)?)?;
    d.set_item("acceleration", matrix(py, &out.acceleration, ns)?)?;
    d.set_item("damper_x", matrix(py, &out.damper_x, ns)?)?;
    d.set_item("damper_v", matrix(py, &out.damper_v, ns)?)?;
    d.set_item("damper_force", matrix(py, &out.damper_force, ns)?)?;
    d.set_item(
        "damper_static_force",
        PyArray1::from_vec(py, out.damper_static_force),
    )?;
    d.set_item("tyre_q", matrix(py, &out.tyre_q, ns)?)?;
    d.set_item("tyre_force", matrix(py, &out.tyre_force, ns)?)?;
    let e = PyDict::new(py);
    e.set_item("input", PyArray1::from_vec(py, out.energy.input))?;
    e.set_item("damper", PyArray1::from_vec(py, out.energy.damper))?;
    e.set_item("link", PyArray1::from_vec(py, out.energy.link))?;
    e.set_item("tyre", PyArray1::from_vec(py, out.energy.tyre))?;
    e.set_item("stored", PyArray1::from_vec(py, out.energy.stored))?;
    e.set_item("residual", residual)?;
    d.set_item("energy", e)?;
    d.set_item("final_state", PyArray1::from_vec(py, out.final_state))?;
    d.set_item("solver", out.solver)?;
    if let Some(x0) = x0 {
        d.set_item("x0", x0)?;
    }
    let stats = PyDict::new(py);
    stats.set_item("accepted", out.stats.accepted)?;
    stats.set_item("rejected", out.stats.rejected)?;
    stats.set_item("rhs_evals", out.stats.rhs_evals)?;
    d.set_item("stats", stats)?;
    Ok(d)
}

/// Integrates `vehicle` from rest at static equilibrium over the output times
/// `t` (s, strictly increasing), with every damper model in the loop.
///
/// Input: either `road` (a RoadProfile) at `speed` (m/s), the front axle at
/// `x0` m at t = 0 (default: first sample + wheelbase, so every wheel starts on
/// the road; the rear wheels see the front's road wheelbase/speed later),
/// optionally faded in over `fade_in` m; or `harmonic = (amplitudes per tyre m,
/// frequency Hz, delays per tyre s)`. Solver 'auto' (RK4, 2 ms), 'rk4' (`step`
/// s) or 'dopri5'. Returns a dict of arrays ([element, sample]): `t`,
/// `displacement`, `velocity`, `acceleration` (DOFs), `damper_x`, `damper_v`,
/// `damper_force` (extension and tension positive, force at rest removed),
/// `damper_static_force`, `tyre_q`, `tyre_force` (dynamic, upwards on the
/// wheel), `energy` (cumulative J: input, damper, link, tyre, stored; residual),
/// names, `final_state`, `solver`, `stats`.
#[pyfunction]
#[pyo3(signature = (vehicle, t, road=None, speed=None, x0=None, fade_in=0.0, harmonic=None, solver="auto", step=None, rtol=1e-6, atol=1e-9, max_steps=None, initial_state=None))]
#[allow(clippy::too_many_arguments)]
pub fn ride_simulate<'py>(
    py: Python<'py>,
    vehicle: &Vehicle,
    t: PyReadonlyArray1<'py, f64>,
    road: Option<&RoadProfile>,
    speed: Option<f64>,
    x0: Option<f64>,
    fade_in: f64,
    harmonic: Option<(Vec<f64>, f64, Vec<f64>)>,
    solver: &str,
    step: Option<f64>,
    rtol: f64,
    atol: f64,
    max_steps: Option<u64>,
    initial_state: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let choice = crate::engine::solver_choice(
        solver,
        rtol,
        atol,
        step,
        max_steps,
        Some(ride::DEFAULT_STEP),
    )?;
    let t = t.as_slice()?.to_vec();
    let v = vehicle.inner.clone();
    match (road, harmonic) {
        (Some(road), None) => {
            let speed = speed
                .ok_or_else(|| param_err("speed", "missing", "is needed (m/s) with a road"))?;
            let profile = road.inner.clone();
            let mut ex = RoadInput::new(&profile, &v, speed)
                .map_err(to_py)?
                .with_fade_in(fade_in)
                .map_err(to_py)?;
            if let Some(x) = x0 {
                ex = ex.starting_at(x);
            }
            let x_start = ex.x0;
            let vv = v.clone();
            let out = detached(py, move || {
                ride::simulate_from(&vv, &ex, &t, &choice, initial_state.as_deref())
                    .map_err(|e| e.to_string())
            })?;
            output_dict(py, &v, out, Some(x_start))
        }
        (None, Some((amplitude, frequency, delay))) => {
            let ex = HarmonicInput {
                amplitude,
                frequency,
                delay,
            };
            let vv = v.clone();
            let out = detached(py, move || {
                ride::simulate_from(&vv, &ex, &t, &choice, initial_state.as_deref())
                    .map_err(|e| e.to_string())
            })?;
            output_dict(py, &v, out, None)
        }
        _ => Err(SimulationError::new_err(
            "give either road (with speed) or harmonic, not both or neither",
        )),
    }
}
