//! Loading an `.fmu`, whatever its standard: unzip the archive, read `modelDescription.xml`,
//! write the binary into a private temporary directory and `dlopen` it, never to unload it;
//! resolving the binary's functions by name (`sym!`) into a standard's table of them
//! (`function_table!`, its C types by `status_functions!`); and reading the C strings an
//! FMU hands back. The per-standard parts (which model description, which binary folder, which
//! function table) are the arguments of [`load`].

use std::ffi::{CStr, c_char};
use std::fmt;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

/// Where a standard keeps its binary and how the host names its temporary directories.
#[derive(Debug, Clone, Copy)]
pub struct Layout {
    /// The folder of `binaries/` holding this platform's binary (`linux64`, `x86_64-linux`).
    pub platform: &'static str,
    /// The start of the temporary directory's name (`fmi-host`, `fmi3-host`).
    pub dir_prefix: &'static str,
}

/// An unpacked, loaded FMU: its model description, its binary's functions and where its
/// files are.
#[derive(Debug)]
pub struct Loaded<M, A> {
    pub md: M,
    pub api: A,
    /// The private temporary directory (removed by the owner when done).
    pub dir: PathBuf,
    /// `<dir>/resources`, created empty.
    pub resources: PathBuf,
}

static NEXT_DIR: AtomicU64 = AtomicU64::new(0);

/// Every binary loaded; they are never unloaded.
static LOADED: Mutex<Vec<&'static libloading::Library>> = Mutex::new(Vec::new());

/// Unzips `path`, reads `modelDescription.xml` with `parse`, takes the model identifier from
/// `identify` (which also rejects a model description of the wrong standard) and loads
/// `binaries/<platform>/<modelIdentifier>.so`, whose functions `resolve` looks up. The binary
/// is never unloaded (so a leak checker still sees its symbols at exit, and no state an FMU
/// keeps in statics is torn down). Every error names `path`.
pub fn load<M, A>(
    path: &Path,
    layout: Layout,
    parse: impl FnOnce(&str) -> Result<M, String>,
    identify: impl FnOnce(&M) -> Result<String, String>,
    resolve: impl FnOnce(&M, &'static libloading::Library) -> Result<A, String>,
) -> Result<Loaded<M, A>, String> {
    let fail = |e: &dyn fmt::Display| format!("{}: {e}", path.display());
    let file = std::fs::File::open(path).map_err(|e| fail(&e))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| fail(&e))?;
    let xml = read_entry(&mut zip, "modelDescription.xml").map_err(|e| fail(&e))?;
    let xml = String::from_utf8(xml).map_err(|e| fail(&e))?;
    let md = parse(&xml).map_err(|e| fail(&format!("modelDescription.xml: {e}")))?;
    let id = identify(&md).map_err(|e| fail(&e))?;
    let binary_name = format!("binaries/{}/{id}.so", layout.platform);
    let binary = read_entry(&mut zip, &binary_name).map_err(|e| fail(&e))?;

    let n = NEXT_DIR.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("{}-{}-{n}-{id}", layout.dir_prefix, std::process::id()));
    let so = dir.join(&binary_name);
    let resources = dir.join("resources");
    let created = (|| {
        std::fs::create_dir_all(so.parent().unwrap_or(&dir))?;
        std::fs::create_dir_all(&resources)?;
        std::fs::write(&so, &binary)
    })();
    created.map_err(|e| fail(&format!("{}: {e}", dir.display())))?;
    // SAFETY: loading runs the binary's initialisers; an FMU binary is trusted to that extent.
    let library = unsafe { libloading::Library::new(&so) }.map_err(|e| fail(&e))?;
    let library: &'static libloading::Library = Box::leak(Box::new(library));
    // Kept reachable, so a leak checker does not count the deliberately never-unloaded
    // binaries as lost.
    LOADED.lock().unwrap_or_else(|p| p.into_inner()).push(library);
    let api = resolve(&md, library).map_err(|e| fail(&e))?;
    Ok(Loaded { md, api, dir, resources })
}

fn read_entry<R: Read + std::io::Seek>(zip: &mut zip::ZipArchive<R>, name: &str) -> Result<Vec<u8>, String> {
    let mut entry = zip.by_name(name).map_err(|e| format!("{name}: {e}"))?;
    let mut bytes = Vec::new();
    entry.read_to_end(&mut bytes).map_err(|e| format!("{name}: {e}"))?;
    Ok(bytes)
}

/// The function `$name` of `library`, copied out as a function pointer (the type is the
/// field's), or an error naming the missing symbol. Used inside an `unsafe fn resolve` whose
/// caller guarantees that `library` exports it with the standard's signature and is never
/// unloaded, so the copied pointer stays valid.
macro_rules! sym {
    ($library:ident, $name:literal) => {{
        // SAFETY: guaranteed by the caller of `resolve` (see above).
        let symbol = unsafe { $library.get(concat!($name, "\0").as_bytes()) }
            .map_err(|e| format!("the binary does not export {}: {e}", $name))?;
        *symbol
    }};
}
pub(crate) use sym;

/// The function `$f` of an instance's table called on it, `($self.fmu.api.$f)($self.c, args…)`,
/// as a [`Status`](crate::recorder::Status): the instance methods of both standards.
macro_rules! call {
    ($self:ident, $f:ident ( $($arg:expr),* )) => {{
        // SAFETY: `c` is this live instance; every pointer argument is NULL or points to at
        // least as many elements as the count passed with it (see `crate::pointers`), valid for
        // the call.
        $crate::recorder::Status::from_c(unsafe { ($self.fmu.api.$f)($self.c, $($arg),*) })
    }};
}
pub(crate) use call;

/// The FMU-state methods of an instance, alike in both standards but for the name of
/// deserializing (`$deserialize`), each calling the function of its name ([`call!`]).
macro_rules! fmu_state_methods {
    ($deserialize:ident) => {
        /// `GetFMUstate(c, state)`: `state` is the importer's FMU-state variable (NULL for
        /// `None`); its value on entry is passed as is (0 asks for a new state).
        pub fn get_fmu_state(&self, state: Option<&mut usize>) -> $crate::recorder::Status {
            call!(self, get_fmu_state($crate::pointers::slot(state)))
        }

        pub fn set_fmu_state(&self, state: usize) -> $crate::recorder::Status {
            call!(self, set_fmu_state($crate::pointers::handle(state)))
        }

        pub fn free_fmu_state(&self, state: Option<&mut usize>) -> $crate::recorder::Status {
            call!(self, free_fmu_state($crate::pointers::slot(state)))
        }

        pub fn serialized_fmu_state_size(&self, state: usize, size: Option<&mut usize>) -> $crate::recorder::Status {
            call!(self, serialized_fmu_state_size($crate::pointers::handle(state), $crate::pointers::out(size)))
        }

        pub fn serialize_fmu_state(&self, state: usize, size: usize, bytes: Option<&mut [u8]>) -> $crate::recorder::Status {
            let bytes = $crate::pointers::array_mut(bytes, size).cast();
            call!(self, serialize_fmu_state($crate::pointers::handle(state), bytes, size))
        }

        pub fn $deserialize(&self, bytes: Option<&[u8]>, size: usize, state: Option<&mut usize>) -> $crate::recorder::Status {
            let bytes = $crate::pointers::array(bytes, size).cast();
            call!(self, $deserialize(bytes, size, $crate::pointers::slot(state)))
        }
    };
}
pub(crate) use fmu_state_methods;

/// The freeing of an instance, alike in both standards: `free_logged`, and `free_now`, which
/// calls `FreeInstance` once whoever asks first (these methods or the instance's `Drop`).
macro_rules! free_methods {
    () => {
        /// `FreeInstance`, returning what the FMU logged during it.
        pub fn free_logged(mut self) -> Vec<$crate::recorder::Message> {
            let mark = self.recorder().len();
            self.free_now();
            self.recorder().since(mark)
        }

        fn free_now(&mut self) {
            if !self.freed {
                self.freed = true;
                // SAFETY: `c` is live and freed exactly once.
                unsafe { (self.fmu.api.free_instance)(self.c) }
            }
        }
    };
}
pub(crate) use free_methods;

/// A standard's table of C functions: a struct with a field per function, of its type, and an
/// `unsafe fn resolve` that looks each up (`sym!`) by the symbol name written beside it, so a
/// function is named once. The attributes before `resolve` are its documentation (with the
/// `# Safety` its caller must guarantee).
macro_rules! function_table {
    (
        $(#[$doc:meta])* pub struct $table:ident;
        $(#[$resolve_doc:meta])* resolve { $($field:ident: $type:ty = $symbol:literal,)+ }
    ) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy)]
        pub struct $table {
            $(pub $field: $type,)+
        }

        impl $table {
            $(#[$resolve_doc])*
            pub unsafe fn resolve(library: &'static libloading::Library) -> Result<Self, String> {
                Ok(Self { $($field: $crate::loader::sym!(library, $symbol),)+ })
            }
        }
    };
}
pub(crate) use function_table;

/// C function types that take an instance first and return a status, as
/// `Name = (the other arguments);` (a type parameter after the name where the standard has one
/// function per value type).
macro_rules! status_functions {
    ($instance:ty => $status:ty; $($(#[$doc:meta])* $name:ident $(<$t:ident>)? = ($($arg:ty),* $(,)?);)+) => {
        $($(#[$doc])* pub type $name $(<$t>)? = unsafe extern "C" fn($instance, $($arg),*) -> $status;)+
    };
}
pub(crate) use status_functions;

/// A string the FMU hands the host (a logger argument, a version), or `"(NULL)"`.
pub(crate) fn c_text(p: *const c_char) -> String {
    if p.is_null() {
        return "(NULL)".into();
    }
    // SAFETY: the FMU passes NUL-terminated strings valid for the duration of the call.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}
