//! An FMU instance driven through the exported C functions, as an importer drives it.
#![allow(dead_code)]

use std::ffi::{c_int, CString};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use multiaxle_fmu::ffi::*;
use multiaxle_fmu::resources::{write_resources, Resources};
use multiaxle_fmu::variables::Variable;
use multiaxle_fmu::FmuKind;

pub const OK: c_int = 0;
pub const DISCARD: c_int = 2;
pub const ERROR: c_int = 3;

/// The repository's scenarios folder.
pub fn scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

/// A fresh folder under the system's temporary folder.
pub fn temp_dir(tag: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let d = std::env::temp_dir().join(format!(
        "multiaxle-fmu-{tag}-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A live instance and its variables.
pub struct Fmu {
    pub c: Fmi2Component,
    pub vars: Vec<Variable>,
    pub dir: PathBuf,
}

pub fn callbacks() -> Fmi2CallbackFunctions {
    Fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    }
}

/// The file: URI of `dir`.
pub fn uri(dir: &Path) -> CString {
    CString::new(format!("file://{}", dir.display())).unwrap()
}

impl Fmu {
    /// Writes the resources of `kind` and instantiates them through `fmi2Instantiate`.
    pub fn new(kind: FmuKind, vehicle: &str, scenario: Option<&Path>) -> Self {
        let dir = temp_dir(kind.name()).join("resources");
        write_resources(kind, vehicle, scenario, &dir).unwrap();
        let res = Resources::load(&dir).unwrap();
        let guid = CString::new(res.guid()).unwrap();
        let name = CString::new(kind.name()).unwrap();
        let cb = callbacks();
        // SAFETY: valid NUL-terminated strings and callbacks for the duration of the call.
        let c = unsafe {
            fmi2Instantiate(
                name.as_ptr(),
                1,
                guid.as_ptr(),
                uri(&dir).as_ptr(),
                &cb,
                0,
                0,
            )
        };
        assert!(!c.is_null(), "instantiation failed");
        Self {
            c,
            vars: res.variables,
            dir,
        }
    }

    pub fn vr(&self, name: &str) -> u32 {
        self.vars
            .iter()
            .position(|v| v.name == name)
            .unwrap_or_else(|| panic!("no variable {name}")) as u32
    }

    pub fn vrs(&self, names: &[String]) -> Vec<u32> {
        names.iter().map(|n| self.vr(n)).collect()
    }

    pub fn setup(&self, start: f64, stop: Option<f64>) -> c_int {
        // SAFETY: a live component.
        unsafe {
            fmi2SetupExperiment(
                self.c,
                0,
                0.0,
                start,
                c_int::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        }
    }

    pub fn enter_init(&self) -> c_int {
        // SAFETY: a live component.
        unsafe { fmi2EnterInitializationMode(self.c) }
    }

    pub fn exit_init(&self) -> c_int {
        // SAFETY: a live component.
        unsafe { fmi2ExitInitializationMode(self.c) }
    }

    /// Setup, enter and exit initialization, all expected to succeed.
    pub fn start(&self, stop: Option<f64>) {
        assert_eq!(self.setup(0.0, stop), OK);
        assert_eq!(self.enter_init(), OK);
        assert_eq!(self.exit_init(), OK);
    }

    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> c_int {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: a live component and arrays of the given length.
        unsafe { fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    pub fn get_real(&self, vrs: &[u32]) -> (c_int, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        // SAFETY: a live component and arrays of the given length.
        let s = unsafe { fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }

    pub fn real(&self, name: &str) -> f64 {
        let (s, v) = self.get_real(&[self.vr(name)]);
        assert_eq!(s, OK, "fmi2GetReal({name})");
        v[0]
    }

    pub fn set_bool(&self, name: &str, value: bool) -> c_int {
        let vr = [self.vr(name)];
        let v = [c_int::from(value)];
        // SAFETY: a live component and arrays of length 1.
        unsafe { fmi2SetBoolean(self.c, vr.as_ptr(), 1, v.as_ptr()) }
    }

    pub fn get_int(&self, name: &str) -> (c_int, c_int) {
        let vr = [self.vr(name)];
        let mut v = [0];
        // SAFETY: a live component and arrays of length 1.
        let s = unsafe { fmi2GetInteger(self.c, vr.as_ptr(), 1, v.as_mut_ptr()) };
        (s, v[0])
    }

    pub fn do_step(&self, t: f64, h: f64) -> c_int {
        // SAFETY: a live component.
        unsafe { fmi2DoStep(self.c, t, h, 1) }
    }

    pub fn terminated(&self) -> bool {
        let mut v = 0;
        // SAFETY: a live component and a writable int.
        assert_eq!(unsafe { fmi2GetBooleanStatus(self.c, 3, &mut v) }, OK);
        v != 0
    }

    pub fn reset(&self) -> c_int {
        // SAFETY: a live component.
        unsafe { fmi2Reset(self.c) }
    }

    pub fn names(&self, causality: multiaxle_fmu::variables::Causality) -> Vec<String> {
        self.vars
            .iter()
            .filter(|v| v.causality == causality)
            .map(|v| v.name.clone())
            .collect()
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: the component from fmi2Instantiate, freed once.
        unsafe { fmi2FreeInstance(self.c) };
        if let Some(parent) = self.dir.parent() {
            let _ = std::fs::remove_dir_all(parent);
        }
    }
}
