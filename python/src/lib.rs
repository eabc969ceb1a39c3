//! `tsph._tsph`: the extension module of the Python package `tsph` (python/tsph/__init__.py
//! re-exports it and adds `sweep`). Everything numeric is the host library's (`tsph-host`): the
//! case files, the validation, the run ([`tsph_host::run::OwnedRun`]) and the run into a folder
//! ([`tsph_host::run::run_watched`], as `tsph run`).

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyKeyError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use pyo3::IntoPyObjectExt;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Mutex};
use std::time::{Duration, Instant};
use tsph_host::case::file::Loaded;
use tsph_host::case::{self, setup, InputError};
use tsph_host::error::{RunError as HostError, Signal};
use tsph_host::run::{OwnedRun, Watch};

mod key;

pyo3::create_exception!(
    tsph,
    CaseError,
    PyValueError,
    "A bad case: what `tsph check` or `tsph run` would refuse (exit code 2).\n\n\
     Attributes: `key` (the case key it names, `\"material.young\"`, `\"boundary[0].normal\"`, or None), \
     `file` (the case file, or the label given to `Case.from_toml` / `Case.from_dict`), `line` (1-based \
     line in that file, or None), `location` and `message` (as the command prints them: \
     `error: {location}: {message}`)."
);
pyo3::create_exception!(
    tsph,
    RunError,
    PyRuntimeError,
    "A run that failed: a numerical failure (the run is left at its last good step; `tsph.run` \
     leaves the folder marked incomplete, as the command does) or an output that could not be written."
);

/// Where a case came from and what was set on it.
#[derive(Clone, Debug)]
struct Source {
    /// The file name (or label), for messages and the default case name.
    file: String,
    /// The text as read.
    text: String,
    /// `(key, value)` set on it, in order.
    sets: Vec<(String, toml::Value)>,
}

impl Source {
    /// `true` if every set is a plain `section.key`, which `tsph run --set` takes.
    fn plain(&self) -> bool {
        self.sets.iter().all(|(k, _)| key::plain(k))
    }

    /// The case as the host reads it: the text with the sets as `--set` overrides when they are
    /// plain, else the text with the sets applied (written out again as TOML).
    fn loaded(&self) -> Result<Loaded, InputError> {
        if self.plain() {
            let overrides: Vec<String> = self.sets.iter().map(|(k, v)| format!("{k}={v}")).collect();
            return case::parse(self.file.clone(), self.text.clone(), &overrides);
        }
        let doc = self.doc()?;
        let text = toml::to_string(&doc).map_err(|e| InputError { location: self.file.clone(), message: e.to_string() })?;
        case::parse(self.file.clone(), text, &[])
    }

    /// The document with every set applied.
    fn doc(&self) -> Result<toml::Table, InputError> {
        let mut doc: toml::Table = toml::from_str(&self.text).map_err(|e| InputError {
            location: self.file.clone(),
            message: e.to_string().trim_end().to_string(),
        })?;
        for (k, v) in &self.sets {
            key::set(&mut doc, k, v.clone()).map_err(|m| InputError { location: format!("set {k}"), message: m })?;
        }
        Ok(doc)
    }

    /// The error `e` of this case as a `CaseError`.
    fn error(&self, e: &InputError) -> PyErr {
        let rewritten = !self.plain();
        let mut key = message_key(&e.message);
        let (mut location, mut file, mut line) = (e.location.clone(), self.file.clone(), None);
        if let Some(spec) = e.location.strip_prefix("--set ") {
            key = Some(spec.split('=').next().unwrap_or(spec).trim().to_string());
        } else if let Some(spec) = e.location.strip_prefix("set ") {
            key = Some(spec.to_string());
        } else if let Some((f, n)) = e.location.rsplit_once(':').and_then(|(f, n)| n.parse::<usize>().ok().map(|n| (f, n))) {
            file = f.to_string();
            line = (!rewritten).then_some(n);
        } else if !e.location.is_empty() {
            file = e.location.clone();
        }
        if rewritten {
            // Lines of the text written out again mean nothing to the user: name the set, or the file.
            location = match &key {
                Some(k) if self.sets.iter().any(|(s, _)| s == k) => format!("set {k}"),
                _ => file.clone(),
            };
        }
        let shown = if location.is_empty() { e.message.clone() } else { format!("{location}: {}", e.message) };
        Python::attach(|py| {
            let err = CaseError::new_err(shown);
            let v = err.value(py);
            let _ = v.setattr("key", key);
            let _ = v.setattr("file", file);
            let _ = v.setattr("line", line);
            let _ = v.setattr("location", location);
            let _ = v.setattr("message", e.message.clone());
            err
        })
    }

    /// The validated case, or its `CaseError`.
    fn setup(&self) -> PyResult<(Loaded, setup::Setup)> {
        let l = self.loaded().map_err(|e| self.error(&e))?;
        let s = setup::prepare(&l).map_err(|e| self.error(&e))?;
        Ok((l, s))
    }
}

/// The key a host message names: its leading `` `section.key` ``, with the entry of an array of
/// tables (`` `boundary.normal` (entry 1 of [[boundary]]) `` is `boundary[0].normal`).
fn message_key(m: &str) -> Option<String> {
    let rest = m.strip_prefix('`')?;
    let (k, after) = rest.split_once('`')?;
    if let Some(n) = after.trim_start().strip_prefix("(entry ").and_then(|a| a.split_whitespace().next()).and_then(|n| n.parse::<usize>().ok()) {
        if let Some((section, field)) = k.split_once('.') {
            return Some(format!("{section}[{}].{field}", n.saturating_sub(1)));
        }
    }
    Some(k.to_string())
}

/// A Python value as a TOML value.
fn to_toml(v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    use toml::Value as V;
    if v.is_instance_of::<PyBool>() {
        return Ok(V::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(V::Integer(v.extract()?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(V::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(V::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            let k: String = k.extract().map_err(|_| PyTypeError::new_err("case keys must be strings"))?;
            if !x.is_none() {
                t.insert(k, to_toml(&x)?);
            }
        }
        return Ok(V::Table(t));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        return Ok(V::Array(v.try_iter()?.map(|x| to_toml(&x?)).collect::<PyResult<_>>()?));
    }
    // numpy scalars and arrays, and other numbers.
    if v.hasattr("tolist")? {
        let l = v.call_method0("tolist")?;
        if !l.is(v) {
            return to_toml(&l);
        }
    }
    if let Ok(i) = v.extract::<i64>() {
        return Ok(V::Integer(i));
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(V::Float(x));
    }
    Err(PyTypeError::new_err(format!("cannot put a {} in a case (numbers, strings, booleans, lists and dicts)", v.get_type().name()?)))
}

/// A TOML value as a Python value.
fn to_py(py: Python<'_>, v: &toml::Value) -> PyResult<Py<PyAny>> {
    use toml::Value as V;
    match v {
        V::String(s) => s.into_py_any(py),
        V::Integer(i) => i.into_py_any(py),
        V::Float(x) => x.into_py_any(py),
        V::Boolean(b) => b.into_py_any(py),
        V::Datetime(d) => d.to_string().into_py_any(py),
        V::Array(a) => PyList::new(py, a.iter().map(|x| to_py(py, x)).collect::<PyResult<Vec<_>>>()?)?.into_py_any(py),
        V::Table(t) => {
            let d = PyDict::new(py);
            for (k, x) in t {
                d.set_item(k, to_py(py, x)?)?;
            }
            d.into_py_any(py)
        }
    }
}

/// A tsph case: a case file (TOML) and the values set on it.
///
/// Build one with `Case.load(path)`, `Case.from_toml(text)` or `Case.from_dict(d)`; change it with
/// `case.set("material.young", 2e11)` (entries of arrays of tables too:
/// `case.set("boundary[0].normal", -1e6)`); `case.check()` validates it and reports the run as
/// `tsph check` does. Every refusal raises `tsph.CaseError` with the key, file, line and message
/// the command prints. Cases pickle (for `tsph.sweep`) and copy (`case.copy()`).
#[pyclass(module = "tsph", name = "Case")]
#[derive(Clone)]
struct Case {
    src: Source,
}

fn read(src: Source) -> PyResult<Case> {
    src.loaded().map_err(|e| src.error(&e))?;
    Ok(Case { src })
}

#[pymethods]
impl Case {
    /// Reads a case file (as `tsph run FILE` does): `Case.load("host/cases/bar_elastic.toml")`.
    /// Raises `CaseError` if it cannot be read or parsed.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Case> {
        let l = case::load(&path, &[]).map_err(|e| {
            Source { file: path.display().to_string(), text: String::new(), sets: vec![] }.error(&e)
        })?;
        Ok(Case { src: Source { file: l.file, text: l.text, sets: vec![] } })
    }

    /// A case from TOML text. `file` labels it in messages, and its stem is the case name unless
    /// the text sets `case.name`.
    #[staticmethod]
    #[pyo3(signature = (text, file = "case.toml"))]
    fn from_toml(text: String, file: &str) -> PyResult<Case> {
        read(Source { file: file.into(), text, sets: vec![] })
    }

    /// A case from a dict of its sections, as the TOML file would have them:
    /// `{"case": {"kind": "bar1d"}, "geometry": {...}, "probe": [{"name": "v_mid"}], ...}`.
    /// `None` values are left out.
    #[staticmethod]
    #[pyo3(signature = (d, file = "case.toml"))]
    fn from_dict(d: &Bound<'_, PyDict>, file: &str) -> PyResult<Case> {
        let toml::Value::Table(t) = to_toml(d.as_any())? else { unreachable!("a dict is a table") };
        let text = toml::to_string(&t).map_err(|e| PyValueError::new_err(e.to_string()))?;
        read(Source { file: file.into(), text, sets: vec![] })
    }

    /// Sets `key` to `value`, as `tsph run --set key=value` (and beyond it: entries of arrays
    /// of tables `"boundary[0].normal"`, nested tables `"boundary[0].time.duration"`, whole
    /// sections `"initial"`; `"probe[2]"` one past the last entry appends one). The case is read
    /// again at once: a key it does not have, or a value of the wrong type, raises `CaseError`
    /// and leaves the case as it was. Whether the values make a valid run is `check()`'s (and
    /// `Run`'s) to say.
    fn set(&mut self, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        key::parse(key).map_err(|m| self.src.error(&InputError { location: format!("set {key}"), message: m }))?;
        if let (true, Some((first, second))) = (key::plain(key), key.split_once('.')) {
            if let Ok(doc) = self.src.doc() {
                if let Some(toml::Value::Array(a)) = doc.get(first.trim()) {
                    let (first, second) = (first.trim(), second.trim());
                    let message = format!(
                        "`{first}` is an array of tables ([[{first}]], {} entr{}): set one entry's key, `{first}[0].{second}`",
                        a.len(),
                        if a.len() == 1 { "y" } else { "ies" }
                    );
                    return Err(self.src.error(&InputError { location: format!("set {key}"), message }));
                }
            }
        }
        let v = to_toml(value)?;
        let mut next = self.src.clone();
        next.sets.push((key.to_string(), v));
        if let Err(mut e) = next.loaded() {
            // The case read before this set: the error is this set's.
            e.location = format!("set {key}");
            return Err(next.error(&e));
        }
        self.src = next;
        Ok(())
    }

    /// The value at `key` (`"time.dt"`, `"boundary[0].normal"`, `"material"`) with the sets
    /// applied; `KeyError` if the case has none there (the host's defaults are not filled in).
    fn get(&self, py: Python<'_>, key: &str) -> PyResult<Py<PyAny>> {
        let doc = self.src.doc().map_err(|e| self.src.error(&e))?;
        let v = key::get(&doc, key).map_err(PyKeyError::new_err)?;
        to_py(py, v)
    }

    /// The case with its sets applied, as a dict of sections (what `from_dict` takes).
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let doc = self.src.doc().map_err(|e| self.src.error(&e))?;
        to_py(py, &toml::Value::Table(doc))
    }

    /// The case with its sets applied, as TOML text (the file's own text if nothing was set).
    fn to_toml(&self) -> PyResult<String> {
        if self.src.sets.is_empty() {
            return Ok(self.src.text.clone());
        }
        let doc = self.src.doc().map_err(|e| self.src.error(&e))?;
        toml::to_string(&doc).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The sets so far, as `(key, value)` pairs.
    #[getter]
    fn sets(&self, py: Python<'_>) -> PyResult<Vec<(String, Py<PyAny>)>> {
        self.src.sets.iter().map(|(k, v)| Ok((k.clone(), to_py(py, v)?))).collect()
    }

    /// The file (or label) the case was read from.
    #[getter]
    fn file(&self) -> String {
        self.src.file.clone()
    }

    /// The case name (`case.name`, else the file's stem): the name of its output files. Raises
    /// `CaseError` for an invalid case.
    #[getter]
    fn name(&self) -> PyResult<String> {
        Ok(self.src.setup()?.1.name)
    }

    /// A copy to set other values on.
    fn copy(&self) -> Case {
        self.clone()
    }

    fn __copy__(&self) -> Case {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Case {
        self.clone()
    }

    /// Validates the case as `tsph check` does (the particles are set up, a few steps timed) and
    /// returns its report as a dict: `name`, `kind`, `method`, `precision`, `n_real`,
    /// `n_virtual`, `steps`, `dt`, `end_time`, `wave_speed`, `courant` (per axis, `{"dx": ...}`),
    /// `dt_limit` (None if unconditionally stable), `stable`, `report` (each line of the
    /// command's report by its heading, `"particles"`, `"memory"`, `"run_time"`, ...: lists for
    /// repeated or continued lines) and `text` (the report as the command prints it). Raises
    /// `CaseError` for a case the command refuses.
    fn check(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let (_, s) = self.src.setup()?;
        let s2 = s.clone();
        let text = py.detach(move || tsph_host::run::check::check(&s2)).map_err(|e| self.run_error(e))?;
        let d = PyDict::new(py);
        let (nr, nv) = s.geometry.counts_for(&s.method);
        // The fastest material's (as `tsph check --json`).
        let c = tsph_host::run::check::wave_speed(&s);
        d.set_item("name", &s.name)?;
        d.set_item("kind", s.geometry.kind())?;
        d.set_item("method", s.method.name())?;
        d.set_item("precision", &s.precision)?;
        d.set_item("n_real", nr)?;
        d.set_item("n_virtual", nv)?;
        d.set_item("steps", s.steps)?;
        d.set_item("dt", s.dt)?;
        d.set_item("end_time", s.steps as f64 * s.dt)?;
        d.set_item("wave_speed", c)?;
        let limit = tsph_host::run::check::dt_limit(&s);
        d.set_item("dt_limit", limit)?;
        d.set_item("stable", limit.is_none_or(|l| s.dt <= l * (1.0 + 1e-12)))?;
        let report = PyDict::new(py);
        let courant = PyDict::new(py);
        let mut last: Option<String> = None;
        for line in text.lines().skip(1) {
            let (head, value) = (line.get(..17).unwrap_or(line).trim(), line.get(17..).unwrap_or("").trim());
            let k = if head.is_empty() { last.clone() } else { Some(head.replace(' ', "_").to_lowercase()) };
            let Some(k) = k else { continue };
            if k == "courant" {
                // `c dt / dx = 0.9900 (dx = ...)`
                if let Some((axis, rest)) = value.strip_prefix("c dt / ").and_then(|r| r.split_once(" = ")) {
                    if let Some(x) = rest.split_whitespace().next().and_then(|x| x.parse::<f64>().ok()) {
                        courant.set_item(axis, x)?;
                    }
                }
            }
            match report.get_item(&k)? {
                Some(old) if old.is_instance_of::<PyList>() => old.cast::<PyList>()?.append(value)?,
                Some(old) => report.set_item(&k, PyList::new(py, [old, value.into_pyobject(py)?.into_any()])?)?,
                None => report.set_item(&k, value)?,
            }
            last = Some(k);
        }
        d.set_item("courant", courant)?;
        d.set_item("report", report)?;
        d.set_item("text", text.trim_end())?;
        Ok(d.into_any().unbind())
    }

    fn __repr__(&self) -> String {
        let sets: Vec<String> = self.src.sets.iter().map(|(k, v)| format!("{k}={v}")).collect();
        if sets.is_empty() {
            format!("Case({:?})", self.src.file)
        } else {
            format!("Case({:?}, set {})", self.src.file, sets.join(", "))
        }
    }

    fn __reduce__(&self, py: Python<'_>) -> PyResult<(Py<PyAny>, Py<PyAny>)> {
        let sets: Vec<(String, String)> = self.src.sets.iter().map(|(k, v)| (k.clone(), v.to_string())).collect();
        let f = py.get_type::<Case>().getattr("_from_parts")?.unbind();
        Ok((f, (self.src.file.clone(), self.src.text.clone(), sets).into_py_any(py)?))
    }

    /// For pickling: a case from its parts (file label, text, sets as TOML values).
    #[staticmethod]
    fn _from_parts(file: String, text: String, sets: Vec<(String, String)>) -> PyResult<Case> {
        let sets = sets
            .into_iter()
            .map(|(k, v)| {
                let mut t: toml::Table = toml::from_str(&format!("v = {v}")).map_err(|e| PyValueError::new_err(e.to_string()))?;
                Ok((k, t.remove("v").unwrap_or(toml::Value::String(v))))
            })
            .collect::<PyResult<_>>()?;
        Ok(Case { src: Source { file, text, sets } })
    }
}

impl Case {
    /// A host run error as a Python one.
    fn run_error(&self, e: HostError) -> PyErr {
        run_error(&self.src, e)
    }
}

fn run_error(src: &Source, e: HostError) -> PyErr {
    match e {
        HostError::Input(i) => src.error(&i),
        HostError::Interrupted(..) => pyo3::exceptions::PyKeyboardInterrupt::new_err(e.to_string()),
        HostError::Numerical(m) | HostError::Io(m) => RunError::new_err(m),
    }
}

/// An open run of a case, stepped from Python.
///
/// `Run(case)` sets the case up (particles, initial state, probes) in a workspace sized for it
/// at run time; `run.step(n)` and `run.run_to(t)` step it with the GIL released (other Python
/// threads run meanwhile) and honour Ctrl-C between steps: `KeyboardInterrupt`, with the run
/// left at the last step taken (it can go on). `run.fields()` gives the particles' fields as numpy
/// arrays, `run.probes()` the probe histories, `run.energy()` the energy ledger. The same solver
/// as `tsph run`, step for step the same bits. Nothing is written; `tsph.run(case, out=...)`
/// writes the command's folder.
#[pyclass(module = "tsph", name = "Run")]
struct Run {
    src: Source,
    run: Option<OwnedRun>,
    /// Steps per call of the run's thread: sized to take about 50 ms, so that Ctrl-C is heard
    /// within about that and the calls cost nothing next to the steps.
    chunk: u64,
}

/// The seconds a chunk of steps aims at.
const CHUNK_SECONDS: f64 = 0.05;

impl Run {
    fn open(&mut self) -> PyResult<&mut OwnedRun> {
        self.run.as_mut().ok_or_else(|| PyValueError::new_err("the run is closed"))
    }
    fn get(&self) -> PyResult<&OwnedRun> {
        self.run.as_ref().ok_or_else(|| PyValueError::new_err("the run is closed"))
    }
}

#[pymethods]
impl Run {
    /// Opens a run of `case` (a `Case`, or a path to a case file). Raises `CaseError` for a case
    /// `tsph run` refuses.
    #[new]
    fn new(py: Python<'_>, case: &Bound<'_, PyAny>) -> PyResult<Run> {
        let case = as_case(case)?;
        let (_, s) = case.src.setup()?;
        let run = py.detach(move || OwnedRun::open(s)).map_err(|e| case.run_error(e))?;
        Ok(Run { src: case.src.clone(), run: Some(run), chunk: 1 })
    }

    /// Takes `n` steps (fewer if the case's end comes first) and returns the steps taken.
    /// Raises `tsph.RunError` on a numerical failure (the run stays at the last step taken) and
    /// `KeyboardInterrupt` on Ctrl-C (the run stays at the last whole step).
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<u64> {
        let mut done = 0;
        while done < n {
            let k = self.chunk.min(n - done);
            let t0 = Instant::now();
            let run = self.open()?;
            let taken = py.detach(|| run.step(k));
            let taken = taken.map_err(|e| run_error(&self.src, e))?;
            done += taken;
            if taken < k {
                break;
            }
            let dt = t0.elapsed().as_secs_f64();
            if dt < CHUNK_SECONDS / 2.0 && k == self.chunk {
                self.chunk = (self.chunk * 2).min(1 << 20);
            } else if dt > 2.0 * CHUNK_SECONDS {
                self.chunk = (self.chunk / 2).max(1);
            }
            py.check_signals()?;
        }
        Ok(done)
    }

    /// Steps until the time reached is `t` [s] (to a millionth of a step), at most to the
    /// case's end; returns the steps taken. As `step` for failures and Ctrl-C.
    fn run_to(&mut self, py: Python<'_>, t: f64) -> PyResult<u64> {
        let n = self.get()?.steps_to(t);
        self.step(py, n)
    }

    /// Steps to the case's end (`time.end`); returns the steps taken.
    fn run_to_end(&mut self, py: Python<'_>) -> PyResult<u64> {
        let r = self.get()?;
        let n = r.setup().steps - r.steps();
        self.step(py, n)
    }

    /// The time reached [s]: steps times `dt`.
    #[getter]
    fn time(&self) -> PyResult<f64> {
        Ok(self.get()?.time())
    }

    /// Steps taken.
    #[getter]
    fn steps(&self) -> PyResult<u64> {
        Ok(self.get()?.steps())
    }

    /// The case's steps in all (`time.end / time.dt`).
    #[getter]
    fn total_steps(&self) -> PyResult<u64> {
        Ok(self.get()?.setup().steps)
    }

    /// The time step [s].
    #[getter]
    fn dt(&self) -> PyResult<f64> {
        Ok(self.get()?.setup().dt)
    }

    /// The case name.
    #[getter]
    fn name(&self) -> PyResult<String> {
        Ok(self.get()?.setup().name.clone())
    }

    /// The largest speed reached so far [m/s].
    #[getter]
    fn max_speed(&mut self) -> PyResult<f64> {
        self.open()?.with(|r, _| r.max_speed()).map_err(|e| run_error(&self.src, e))
    }

    /// The real particles now, as numpy arrays (f64, one row per particle, in lattice order:
    /// x fastest, then y, then z): `positions` (reference, as the VTU's points) and `deformed`
    /// (reference plus displacement), `displacement` and `velocity` (n x D, D the case's
    /// dimension), `stress` (n x 6: xx, yy, zz, xy, yz, zx; Pa, tension positive), and every
    /// other array the VTU snapshots hold, by their names there: `evp` (equivalent viscoplastic
    /// strain), `sxx`, `syy`, `szz`, `sxy` (and `syz`, `szx` in 3D), `von_mises` and `pressure`
    /// (Pa, pressure positive in compression), the total strain (`strain` in 1D; `exx`, `eyy`,
    /// `ezz`, `exy` in 2D, with `eyz`, `ezx` in 3D; tensor shear) and, for a body of several
    /// materials, `material` (uint8, the index into `case.check()`'s materials); `present` (bool:
    /// the lattice slots that are particles of the body, all of them for the whole box; the
    /// VTU's rows are `f[k][f["present"]]`), `t` (s) and `grid` (the lattice's C-order shape,
    /// `(ny, nx)` in 2D: `f["evp"].reshape(f["grid"])`). Raises `ValueError` for Newmark (nodes
    /// and elements, no particles).
    fn fields(&mut self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let dim = self.get()?.setup().geometry.dim();
        let run = self.open()?;
        let snap = py.detach(|| run.with(|r, _| r.snapshot())).map_err(|e| run_error(&self.src, e))?;
        let Some(s) = snap else {
            return Err(PyValueError::new_err("a Newmark run has nodes and elements, not particles: use probes()"));
        };
        let n = s.fields.len();
        let d = PyDict::new(py);
        let coord = |i: usize, k: usize, xy: &[[f64; 2]], z: &[f64]| if k < 2 { xy[i][k] } else { z[i] };
        let table = |cols: usize, f: &dyn Fn(usize, usize) -> f64| -> PyResult<Bound<'_, PyAny>> {
            let mut v = Vec::with_capacity(n * cols);
            for i in 0..n {
                for k in 0..cols {
                    v.push(f(i, k));
                }
            }
            Ok(PyArray1::from_vec(py, v).reshape([n, cols])?.into_any())
        };
        d.set_item("positions", table(dim, &|i, k| coord(i, k, &s.reference, &s.z_reference))?)?;
        d.set_item(
            "deformed",
            table(dim, &|i, k| coord(i, k, &s.reference, &s.z_reference) + coord(i, k, &s.disp, &s.z_disp))?,
        )?;
        d.set_item("displacement", table(dim, &|i, k| coord(i, k, &s.disp, &s.z_disp))?)?;
        d.set_item("velocity", table(dim, &|i, k| s.fields[i].v[k])?)?;
        d.set_item("stress", table(6, &|i, k| s.fields[i].s[k])?)?;
        // Every other array of the VTU (the same function writes them there): `evp`, the
        // stress components, `von_mises`, `pressure`, the strain components, `material`.
        for (name, k, v) in tsph_host::outputs::vtu::point_arrays(&s) {
            match (name, k) {
                ("velocity" | "displacement", _) => {}
                ("material", _) => {
                    d.set_item(name, PyArray1::from_vec(py, s.material.clone()))?;
                }
                (_, 1) => {
                    d.set_item(name, PyArray1::from_vec(py, v))?;
                }
                _ => {
                    d.set_item(name, PyArray1::from_vec(py, v).reshape([n, k])?)?;
                }
            }
        }
        // Which lattice slots are particles of the body (all for the whole box): the VTU's rows.
        d.set_item("present", PyArray1::from_vec(py, (0..n).map(|i| s.exists(i)).collect::<Vec<bool>>()))?;
        d.set_item("t", s.t)?;
        let grid: Vec<usize> = match dim {
            1 => vec![s.dims[0]],
            2 => vec![s.dims[1], s.dims[0]],
            _ => vec![s.nz, s.dims[1], s.dims[0]],
        };
        d.set_item("grid", PyTuple::new(py, grid)?)?;
        Ok(d.into_any().unbind())
    }

    /// The probe histories so far, as numpy arrays: `t` (s) and one array per probe, by name,
    /// one value at `t = 0` and one per step (what `history.csv` holds).
    fn probes(&mut self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let names: Vec<String> = self.get()?.setup().probes.iter().map(|p| p.name.clone()).collect();
        let k = names.len();
        let run = self.open()?;
        let (t, cols) = py
            .detach(|| {
                run.with(move |_, h| {
                    let t: Vec<f64> = h.iter().map(|r| r.0).collect();
                    let cols: Vec<Vec<f64>> = (0..k).map(|j| h.iter().map(|r| r.1[j]).collect()).collect();
                    (t, cols)
                })
            })
            .map_err(|e| run_error(&self.src, e))?;
        let d = PyDict::new(py);
        d.set_item("t", PyArray1::from_vec(py, t))?;
        for (name, c) in names.iter().zip(cols) {
            d.set_item(name, PyArray1::from_vec(py, c))?;
        }
        Ok(d.into_any().unbind())
    }

    /// The energy ledger so far (what `energy.csv` holds), as numpy arrays: `t`, `kinetic`,
    /// `elastic`, `dissipated`, `work`, `balance` (J per unit cross-section in 1D, per unit
    /// thickness in 2D); None for Newmark.
    fn energy(&mut self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let run = self.open()?;
        let rows = py.detach(|| run.with(|r, _| r.energy().map(|l| l.rows.clone()))).map_err(|e| run_error(&self.src, e))?;
        let Some(rows) = rows else { return Ok(py.None()) };
        let d = PyDict::new(py);
        for (j, name) in ["t", "kinetic", "elastic", "dissipated", "work", "balance"].iter().enumerate() {
            d.set_item(*name, PyArray1::from_vec(py, rows.iter().map(|r| r[j]).collect()))?;
        }
        Ok(d.into_any().unbind())
    }

    /// Frees the run's workspace now (else when the run is garbage-collected).
    fn close(&mut self) {
        self.run = None;
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    fn __exit__(&mut self, _a: &Bound<'_, PyAny>, _b: &Bound<'_, PyAny>, _c: &Bound<'_, PyAny>) {
        self.close();
    }

    fn __repr__(&self) -> String {
        match &self.run {
            Some(r) => format!("Run({:?}, step {} of {}, t = {:e} s)", r.setup().name, r.steps(), r.setup().steps, r.time()),
            None => "Run(closed)".into(),
        }
    }
}

/// A `Case`, or a path to a case file read as one.
fn as_case(obj: &Bound<'_, PyAny>) -> PyResult<Case> {
    if let Ok(c) = obj.cast::<Case>() {
        return Ok(c.borrow().clone());
    }
    let path: PathBuf = obj.extract().map_err(|_| PyTypeError::new_err("expected a tsph.Case or the path of a case file"))?;
    Case::load(path)
}

/// Asks the run to stop (with a checkpoint and its outputs, as on SIGINT) once `flag` is set.
struct Stop<'a>(&'a AtomicBool);

impl Watch for Stop<'_> {
    fn stop(&mut self) -> Option<Signal> {
        self.0.load(Ordering::Relaxed).then_some(Signal::Int)
    }
}

/// Runs `case` into the folder `out` as `tsph run CASE --out OUT` does: the same files, the same
/// checksums, `summary.json` marked incomplete if the run fails. Returns the summary as a dict.
///
/// `force=True` replaces an earlier run's outputs (`--force`); `checkpoint_every=N` writes
/// `checkpoint.bin` every N steps (`tsph resume OUT` continues a killed run). The GIL is released
/// while it runs. Ctrl-C stops it after the current step, with a checkpoint and the outputs so
/// far (as the command on SIGINT), and raises `KeyboardInterrupt`. Raises `CaseError` for a case
/// the command refuses and `tsph.RunError` for a failed run (the folder says why).
#[pyfunction]
#[pyo3(signature = (case, out, force = false, checkpoint_every = None))]
fn run(py: Python<'_>, case: &Bound<'_, PyAny>, out: PathBuf, force: bool, checkpoint_every: Option<u64>) -> PyResult<Py<PyAny>> {
    let case = as_case(case)?;
    if checkpoint_every == Some(0) {
        return Err(PyValueError::new_err("checkpoint_every must be at least 1"));
    }
    let (l, s) = case.src.setup()?;
    let c = tsph_host::run::Control {
        checkpoint_every,
        case_file: l.file.clone(),
        case_text: l.text.clone(),
        overrides: l.overrides.clone(),
        resume: None,
        force,
    };
    let stop = AtomicBool::new(false);
    let (done, wait) = mpsc::channel::<()>();
    let wait = Mutex::new(wait);
    let (result, interrupt) = std::thread::scope(|sc| -> PyResult<_> {
        let worker = std::thread::Builder::new()
            .name("tsph-run".into())
            .stack_size(8 << 20)
            .spawn_scoped(sc, || {
                let r = tsph_host::run::run_watched(&s, &out, &c, &mut Stop(&stop));
                let _ = done.send(());
                r
            })
            .map_err(|e| RunError::new_err(format!("cannot start the run's thread: {e}")))?;
        let mut interrupt = None;
        loop {
            let r = py.detach(|| wait.lock().map(|w| w.recv_timeout(Duration::from_millis(50))).map_err(drop));
            match r {
                Ok(Err(mpsc::RecvTimeoutError::Timeout)) => {}
                _ => break,
            }
            if interrupt.is_none() {
                if let Err(e) = py.check_signals() {
                    stop.store(true, Ordering::Relaxed);
                    interrupt = Some(e);
                }
            }
        }
        let result = worker.join().map_err(|_| RunError::new_err("the run panicked"))?;
        Ok((result, interrupt))
    })?;
    if let Some(e) = interrupt {
        return Err(e);
    }
    let outcome = result.map_err(|e| case.run_error(e))?;
    let json = serde_json::to_string(&outcome.summary).map_err(|e| RunError::new_err(e.to_string()))?;
    Ok(py.import("json")?.call_method1("loads", (json,))?.unbind())
}

/// The extension module.
#[pymodule]
fn _tsph(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Case>()?;
    m.add_class::<Run>()?;
    m.add("CaseError", m.py().get_type::<CaseError>())?;
    m.add("RunError", m.py().get_type::<RunError>())?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
