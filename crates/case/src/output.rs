//! Output writers: the writability check, the CSV time series, VTU frames and the ParaView
//! collection file (docs/CONTRACTS.md).
//!
//! * CSV series, one row per output time, header
//!   `t,dt,E_K,E_P,E_C,E_int,mass,px,py,Lz,max_speed,rho_min,rho_max` (units s, s, J/m, J/m,
//!   J/m, J/m, kg/m, kg/s/m, kg/s/m, kg m/s/m, m/s, kg/m³, kg/m³), flushed after every row.
//! * VTU (VTK XML UnstructuredGrid, ASCII, one `<Piece>`, cells VTK_VERTEX), point data
//!   `rho` (kg/m³), `p` (Pa), `velocity` (3 components, m/s, z = 0), `e` (J/kg), `id`
//!   (UInt32); field data `TimeValue` (s).
//! * `frames.pvd`, a ParaView collection of the frames, rewritten (temp file + rename) after
//!   each frame so that it is always a complete file.

use crate::error::CaseError;
use marea_fluid::{Diagnostics, Fluid, FluidConfig, Particles};
use std::fmt::Write as _;
use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// The CSV header of the time series, exactly as in docs/CONTRACTS.md.
pub const SERIES_HEADER: [&str; 13] = [
    "t",
    "dt",
    "E_K",
    "E_P",
    "E_C",
    "E_int",
    "mass",
    "px",
    "py",
    "Lz",
    "max_speed",
    "rho_min",
    "rho_max",
];

/// Creates `dir` (and its parents) and writes then removes a probe file in it; an error names
/// the folder, what failed and the fix.
pub fn check_writable(dir: &Path) -> Result<(), CaseError> {
    let fail = |what: &str, e: io::Error| CaseError::Output {
        dir: dir.to_path_buf(),
        problem: format!("{what}: {e}"),
        fix: "choose a writable folder with --set output.dir=PATH".to_string(),
    };
    fs::create_dir_all(dir).map_err(|e| fail("cannot create the folder", e))?;
    write_probe(dir).map_err(|e| fail("cannot write and remove a file in the folder", e))
}

/// Writes and removes a probe file in the existing folder `dir`.
fn write_probe(dir: &Path) -> io::Result<()> {
    let probe = dir.join(format!(".marea-write-probe-{}", std::process::id()));
    File::create(&probe).and_then(|mut f| f.write_all(b"probe\n"))?;
    fs::remove_file(&probe)
}

/// As [`check_writable`] without creating anything (for `marea check`): an existing `dir`
/// gets the probe file (written and removed); a missing one is checked through its nearest
/// existing ancestor, which must be a writable folder. Returns whether `dir` exists.
pub fn check_creatable(dir: &Path) -> Result<bool, CaseError> {
    let fail = |what: String| CaseError::Output {
        dir: dir.to_path_buf(),
        problem: what,
        fix: "choose a writable folder with --set output.dir=PATH".to_string(),
    };
    if dir.is_dir() {
        check_writable(dir)?;
        return Ok(true);
    }
    let mut up = dir;
    let ancestor = loop {
        match up.parent() {
            Some(p) if p.as_os_str().is_empty() => break Path::new("."),
            Some(p) if p.exists() => break p,
            Some(p) => up = p,
            None => break Path::new("."),
        }
    };
    if dir.exists() || !ancestor.is_dir() {
        let what = if dir.exists() { dir } else { ancestor };
        return Err(fail(format!("{} is not a folder", what.display())));
    }
    write_probe(ancestor).map_err(|e| {
        fail(format!(
            "cannot create the folder: {} is not writable: {e}",
            ancestor.display()
        ))
    })?;
    Ok(false)
}

/// Full-precision, round-trip text of a float (`{:e}`, e.g. `1.5e-4`).
fn num(v: f64) -> String {
    format!("{v:e}")
}

/// Opens `path` for appending after cutting it to its first `len` bytes (a checkpoint's
/// length: what a run wrote after its checkpoint is dropped).
fn reopen(path: &Path, len: u64) -> io::Result<File> {
    let f = fs::OpenOptions::new().write(true).open(path)?;
    let have = f.metadata()?.len();
    if have < len {
        return Err(io::Error::new(
            io::ErrorKind::UnexpectedEof,
            format!(
                "{} holds {have} bytes, fewer than the {len} of the checkpoint",
                path.display()
            ),
        ));
    }
    f.set_len(len)?;
    let mut f = fs::OpenOptions::new().append(true).open(path)?;
    f.flush()?;
    Ok(f)
}

/// Writer of the CSV time series of the global diagnostics.
pub struct SeriesWriter {
    w: csv::Writer<File>,
}

impl SeriesWriter {
    /// Creates (truncates) the file at `path`, creating its folder, and writes the header.
    pub fn create(path: &Path) -> io::Result<Self> {
        if let Some(parent) = path.parent()
            && !parent.as_os_str().is_empty()
        {
            fs::create_dir_all(parent)?;
        }
        let mut w = csv::Writer::from_writer(File::create(path)?);
        w.write_record(SERIES_HEADER)?;
        w.flush()?;
        Ok(Self { w })
    }

    /// Continues the series at `path` after its first `len` bytes (a checkpoint's length).
    pub fn resume(path: &Path, len: u64) -> io::Result<Self> {
        Ok(Self {
            w: csv::Writer::from_writer(reopen(path, len)?),
        })
    }

    /// Appends the row of time `t` (s) and last step `dt` (s) and flushes it to the file.
    pub fn write(&mut self, t: f64, dt: f64, d: &Diagnostics) -> io::Result<()> {
        let row = [
            t,
            dt,
            d.kinetic,
            d.potential,
            d.compressible,
            d.internal,
            d.mass,
            d.momentum[0],
            d.momentum[1],
            d.angular_momentum,
            d.max_speed,
            d.rho_range[0],
            d.rho_range[1],
        ];
        self.w.write_record(row.iter().map(|&v| num(v)))?;
        self.w.flush()?;
        Ok(())
    }
}

/// Writer of a CSV table with a header of column names and one row of numbers per output
/// time, flushed per row (a run that fails keeps what it wrote).
pub struct TableWriter {
    w: csv::Writer<File>,
    columns: usize,
}

impl TableWriter {
    /// Creates (truncates) the file at `path`, creating its folder, and writes `header`.
    pub fn create(path: &Path, header: &[String]) -> io::Result<Self> {
        if let Some(parent) = path.parent()
            && !parent.as_os_str().is_empty()
        {
            fs::create_dir_all(parent)?;
        }
        let mut w = csv::Writer::from_writer(File::create(path)?);
        w.write_record(header)?;
        w.flush()?;
        Ok(Self {
            w,
            columns: header.len(),
        })
    }

    /// Continues the table at `path` (whose header is `header`) after its first `len` bytes
    /// (a checkpoint's length).
    pub fn resume(path: &Path, header: &[String], len: u64) -> io::Result<Self> {
        Ok(Self {
            w: csv::Writer::from_writer(reopen(path, len)?),
            columns: header.len(),
        })
    }

    /// Appends one row (as many values as header columns; NaN is written for a missing
    /// value, e.g. a probe with no fluid around it) and flushes it.
    ///
    /// # Panics
    /// If `row` does not have one value per column.
    pub fn write(&mut self, row: &[f64]) -> io::Result<()> {
        assert_eq!(row.len(), self.columns, "one value per column");
        self.w.write_record(row.iter().map(|&v| num(v)))?;
        self.w.flush()?;
        Ok(())
    }
}

/// One data array of a binary frame: name, VTK type, components, little-endian bytes.
struct Array {
    name: &'static str,
    vtk_type: &'static str,
    components: usize,
    bytes: Vec<u8>,
}

fn f64_bytes(vals: impl Iterator<Item = f64>, single: bool) -> Vec<u8> {
    let mut b = Vec::new();
    for v in vals {
        if single {
            b.extend_from_slice(&(v as f32).to_le_bytes());
        } else {
            b.extend_from_slice(&v.to_le_bytes());
        }
    }
    b
}

/// The appended block of one array, base64-encoded as VTK's XML writer does: uncompressed,
/// one encoding of the UInt64 byte count and the data; compressed (zlib), the header
/// `[blocks, block size, last partial block size (0: none), compressed sizes…]` and the
/// compressed data encoded apart.
fn block(data: &[u8], zlib: bool) -> io::Result<String> {
    use base64::Engine as _;
    let b64 = base64::engine::general_purpose::STANDARD;
    if !zlib {
        let mut raw = Vec::with_capacity(8 + data.len());
        raw.extend_from_slice(&(data.len() as u64).to_le_bytes());
        raw.extend_from_slice(data);
        return Ok(b64.encode(raw));
    }
    // One block holding the whole array (the header states the block size; several
    // independent zlib streams are what VTK writes by default, but readers that inflate the
    // blocks as one stream, such as `vtkio`, stop after the first).
    let mut header = Vec::new();
    let mut packed = Vec::new();
    if !data.is_empty() {
        let mut e = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::fast());
        e.write_all(data)?;
        packed = e.finish()?;
        for v in [1, data.len(), 0, packed.len()] {
            header.extend_from_slice(&(v as u64).to_le_bytes());
        }
    } else {
        for v in [0u64, 0, 0] {
            header.extend_from_slice(&v.to_le_bytes());
        }
    }
    let mut out = b64.encode(header);
    out.push_str(&b64.encode(packed));
    Ok(out)
}

/// Writes `p` as a VTU file at `path` in `format`: points (x, y, 0), VTK_VERTEX cells, point
/// data `rho` (kg/m³), `p` (= `cfg.pressure(rho)`, Pa), `velocity` (m/s), `e` (J/kg), `id`,
/// field data `TimeValue` = `time` (s). The binary formats keep the data in one appended
/// section, compressed with zlib (`vtkZLibDataCompressor`) and base64-encoded
/// (`encoding="base64"`, `header_type="UInt64"`; raw bytes would be a quarter smaller but are
/// not XML, and XML readers such as the `vtkio` crate stop at a `<` byte in them): `Binary`
/// with the Float64 values (the state exactly), `Compact` with Float32 values.
pub fn write_frame(
    path: &Path,
    p: &Particles,
    cfg: &FluidConfig,
    time: f64,
    format: crate::FrameFormat,
) -> io::Result<()> {
    let (single, zlib) = match format {
        crate::FrameFormat::Ascii => return write_vtu(path, p, cfg, time),
        crate::FrameFormat::Binary => (false, true),
        crate::FrameFormat::Compact => (true, true),
    };
    let n = p.len();
    let real = if single { "Float32" } else { "Float64" };
    let vec3 =
        |a: &[f64], b: &[f64]| f64_bytes(a.iter().zip(b).flat_map(|(&x, &y)| [x, y, 0.0]), single);
    let field = [Array {
        name: "TimeValue",
        vtk_type: "Float64",
        components: 1,
        bytes: time.to_le_bytes().to_vec(),
    }];
    let point_data = [
        Array {
            name: "rho",
            vtk_type: real,
            components: 1,
            bytes: f64_bytes(p.rho.iter().copied(), single),
        },
        Array {
            name: "p",
            vtk_type: real,
            components: 1,
            bytes: f64_bytes(p.rho.iter().map(|&r| cfg.pressure(r)), single),
        },
        Array {
            name: "velocity",
            vtk_type: real,
            components: 3,
            bytes: vec3(&p.u, &p.v),
        },
        Array {
            name: "e",
            vtk_type: real,
            components: 1,
            bytes: f64_bytes(p.e.iter().copied(), single),
        },
        Array {
            name: "id",
            vtk_type: "UInt32",
            components: 1,
            bytes: p.id.iter().flat_map(|i| i.to_le_bytes()).collect(),
        },
    ];
    let points = [Array {
        name: "Points",
        vtk_type: real,
        components: 3,
        bytes: vec3(&p.x, &p.y),
    }];
    let cells = [
        Array {
            name: "connectivity",
            vtk_type: "Int32",
            components: 1,
            bytes: (0..n as i32).flat_map(|i| i.to_le_bytes()).collect(),
        },
        Array {
            name: "offsets",
            vtk_type: "Int32",
            components: 1,
            bytes: (1..=n as i32).flat_map(|i| i.to_le_bytes()).collect(),
        },
        Array {
            name: "types",
            vtk_type: "UInt8",
            components: 1,
            bytes: vec![1u8; n],
        },
    ];
    let mut appended = String::new();
    let mut xml = String::new();
    let mut section = |xml: &mut String, indent: &str, arrays: &[Array]| -> io::Result<()> {
        for a in arrays {
            let comps = if a.components > 1 {
                format!(" NumberOfComponents=\"{}\"", a.components)
            } else {
                String::new()
            };
            let tuples = if a.name == "TimeValue" {
                " NumberOfTuples=\"1\""
            } else {
                ""
            };
            let _ = writeln!(
                xml,
                "{indent}<DataArray type=\"{}\" Name=\"{}\"{comps}{tuples} format=\"appended\" \
                 offset=\"{}\"/>",
                a.vtk_type,
                a.name,
                appended.len()
            );
            appended.push_str(&block(&a.bytes, zlib)?);
        }
        Ok(())
    };
    let _ = writeln!(xml, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        xml,
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" \
         header_type=\"UInt64\"{}>",
        if zlib {
            " compressor=\"vtkZLibDataCompressor\""
        } else {
            ""
        }
    );
    xml.push_str("  <UnstructuredGrid>\n    <FieldData>\n");
    section(&mut xml, "      ", &field)?;
    xml.push_str("    </FieldData>\n");
    let _ = writeln!(
        xml,
        "    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">"
    );
    xml.push_str("      <PointData Scalars=\"rho\" Vectors=\"velocity\">\n");
    section(&mut xml, "        ", &point_data)?;
    xml.push_str("      </PointData>\n      <Points>\n");
    section(&mut xml, "        ", &points)?;
    xml.push_str("      </Points>\n      <Cells>\n");
    section(&mut xml, "        ", &cells)?;
    xml.push_str("      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n");
    xml.push_str("  <AppendedData encoding=\"base64\">\n   _");
    let mut f = BufWriter::new(File::create(path)?);
    f.write_all(xml.as_bytes())?;
    f.write_all(appended.as_bytes())?;
    f.write_all(b"\n  </AppendedData>\n</VTKFile>\n")?;
    f.flush()
}

/// Writes `p` as an ASCII VTU file at `path`: points (x, y, 0), VTK_VERTEX cells, point data
/// `rho`, `p` (= `cfg.pressure(rho)`), `velocity`, `e`, `id`, field data `TimeValue` = `time`.
pub fn write_vtu(path: &Path, p: &Particles, cfg: &FluidConfig, time: f64) -> io::Result<()> {
    let n = p.len();
    let mut s = String::with_capacity(200 + n * 200);
    // `write!` into a String cannot fail.
    let _ = writeln!(s, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        s,
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" \
         header_type=\"UInt64\">"
    );
    s.push_str("  <UnstructuredGrid>\n");
    s.push_str("    <FieldData>\n");
    let _ = writeln!(
        s,
        "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" \
         format=\"ascii\">{}</DataArray>",
        num(time)
    );
    s.push_str("    </FieldData>\n");
    let _ = writeln!(
        s,
        "    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">"
    );
    s.push_str("      <PointData Scalars=\"rho\" Vectors=\"velocity\">\n");
    let scalar = |s: &mut String, name: &str, vals: &mut dyn Iterator<Item = f64>| {
        let _ = writeln!(
            s,
            "        <DataArray type=\"Float64\" Name=\"{name}\" format=\"ascii\">"
        );
        for v in vals {
            let _ = writeln!(s, "{}", num(v));
        }
        s.push_str("        </DataArray>\n");
    };
    // A 3-component Float64 array (x, y, 0) of two per-particle arrays.
    let vector = |s: &mut String, name: &str, a: &[f64], b: &[f64]| {
        let _ = writeln!(
            s,
            "        <DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" \
             format=\"ascii\">"
        );
        for (x, y) in a.iter().zip(b) {
            let _ = writeln!(s, "{} {} 0", num(*x), num(*y));
        }
        s.push_str("        </DataArray>\n");
    };
    scalar(&mut s, "rho", &mut p.rho.iter().copied());
    scalar(&mut s, "p", &mut p.rho.iter().map(|&r| cfg.pressure(r)));
    vector(&mut s, "velocity", &p.u, &p.v);
    scalar(&mut s, "e", &mut p.e.iter().copied());
    s.push_str("        <DataArray type=\"UInt32\" Name=\"id\" format=\"ascii\">\n");
    for &id in &p.id {
        let _ = writeln!(s, "{id}");
    }
    s.push_str("        </DataArray>\n");
    s.push_str("      </PointData>\n");
    s.push_str("      <Points>\n");
    vector(&mut s, "Points", &p.x, &p.y);
    s.push_str("      </Points>\n");
    s.push_str("      <Cells>\n");
    s.push_str("        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for i in 0..n {
        let _ = writeln!(s, "{i}");
    }
    s.push_str("        </DataArray>\n");
    s.push_str("        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for i in 1..=n {
        let _ = writeln!(s, "{i}");
    }
    s.push_str("        </DataArray>\n");
    s.push_str("        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
    for _ in 0..n {
        s.push_str("1\n");
    }
    s.push_str("        </DataArray>\n");
    s.push_str("      </Cells>\n");
    s.push_str("    </Piece>\n");
    s.push_str("  </UnstructuredGrid>\n");
    s.push_str("</VTKFile>\n");
    let mut w = BufWriter::new(File::create(path)?);
    w.write_all(s.as_bytes())?;
    w.flush()
}

/// Writer of numbered VTU frames `frame_00000.vtu`, … and of their collection `frames.pvd`.
pub struct FrameWriter {
    dir: PathBuf,
    frames: Vec<(f64, String)>,
    format: crate::FrameFormat,
}

impl FrameWriter {
    /// A writer into `dir` (created if missing). The frames of an earlier run in `dir`
    /// (`frame_NNNNN.vtu`, the names this writer gives, and `frames.pvd`) are removed, so
    /// that a re-run leaves no stale frame beside its own collection; other files are kept.
    pub fn create(dir: &Path) -> io::Result<Self> {
        fs::create_dir_all(dir)?;
        for entry in fs::read_dir(dir)? {
            let entry = entry?;
            let name = entry.file_name();
            let Some(name) = name.to_str() else {
                continue;
            };
            let ours = name == "frames.pvd"
                || name
                    .strip_prefix("frame_")
                    .and_then(|r| r.strip_suffix(".vtu"))
                    .is_some_and(|n| n.len() >= 5 && n.chars().all(|c| c.is_ascii_digit()));
            if ours && entry.file_type()?.is_file() {
                fs::remove_file(entry.path())?;
            }
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            frames: Vec::new(),
            format: crate::FrameFormat::default(),
        })
    }

    /// The same writer, writing frames in `format`.
    pub fn with_format(mut self, format: crate::FrameFormat) -> Self {
        self.format = format;
        self
    }

    /// Continues the collection in `dir` whose first frames are `frames` (`(time, file)`, a
    /// checkpoint's list): later frames of ours are removed and `frames.pvd` rewritten.
    pub fn resume(dir: &Path, frames: Vec<(f64, String)>) -> io::Result<Self> {
        for entry in fs::read_dir(dir)? {
            let entry = entry?;
            let name = entry.file_name();
            let Some(name) = name.to_str() else {
                continue;
            };
            let index = name
                .strip_prefix("frame_")
                .and_then(|r| r.strip_suffix(".vtu"))
                .filter(|n| n.len() >= 5)
                .and_then(|n| n.parse::<usize>().ok());
            if index.is_some_and(|k| k >= frames.len()) && entry.file_type()?.is_file() {
                fs::remove_file(entry.path())?;
            }
        }
        let w = Self {
            dir: dir.to_path_buf(),
            frames,
            format: crate::FrameFormat::default(),
        };
        w.write_pvd()?;
        Ok(w)
    }

    /// The frames written so far, `(time (s), file name)`.
    pub fn frames(&self) -> &[(f64, String)] {
        &self.frames
    }

    /// Number of frames written so far.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// True when no frame has been written.
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// Path of the last frame written, if any.
    pub fn last_path(&self) -> Option<PathBuf> {
        self.frames.last().map(|(_, f)| self.dir.join(f))
    }

    /// Writes the next frame of `fluid` (at its current time) and rewrites `frames.pvd`;
    /// returns the frame's path.
    pub fn write(&mut self, fluid: &Fluid) -> io::Result<PathBuf> {
        let name = format!("frame_{:05}.vtu", self.frames.len());
        let path = self.dir.join(&name);
        write_frame(
            &path,
            fluid.particles(),
            fluid.config(),
            fluid.time(),
            self.format,
        )?;
        self.frames.push((fluid.time(), name));
        self.write_pvd()?;
        Ok(path)
    }

    /// Writes `frames.pvd` to a temporary file and renames it over the old one.
    fn write_pvd(&self) -> io::Result<()> {
        let mut s = String::new();
        s.push_str("<?xml version=\"1.0\"?>\n");
        s.push_str("<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n");
        s.push_str("  <Collection>\n");
        for (t, file) in &self.frames {
            let _ = writeln!(
                s,
                "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{file}\"/>",
                num(*t)
            );
        }
        s.push_str("  </Collection>\n");
        s.push_str("</VTKFile>\n");
        let tmp = self.dir.join("frames.pvd.tmp");
        {
            let mut f = File::create(&tmp)?;
            f.write_all(s.as_bytes())?;
            f.flush()?;
        }
        fs::rename(&tmp, self.dir.join("frames.pvd"))
    }
}
