//! VTK time series (ParaView: open `particles.pvd`) and CSV diagnostics.
//!
//! Every file is complete after every write: the collection is rewritten after each frame and
//! the CSV flushed after each row, so a run that stops early leaves readable output.

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

pub struct Frame<'a> {
    pub x: &'a [[f64; 2]],
    pub u: &'a [[f64; 2]],
    pub p: &'a [f64],
    pub rho: &'a [f64],
    pub wall: &'a [bool],
}

pub struct VtkSeries {
    dir: PathBuf,
    frames: Vec<(f64, String)>,
}

impl VtkSeries {
    pub fn new(dir: &Path) -> VtkSeries {
        VtkSeries {
            dir: dir.to_path_buf(),
            frames: Vec::new(),
        }
    }

    /// Writes one XML PolyData frame and rewrites the collection file.
    pub fn write(&mut self, time: f64, f: &Frame<'_>) -> std::io::Result<()> {
        let name = format!("frame_{:04}.vtp", self.frames.len());
        let n = f.x.len();
        let mut s = String::with_capacity(n * 96);
        let _ = writeln!(s, "<?xml version=\"1.0\"?>");
        let _ = writeln!(
            s,
            "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\"><PolyData>"
        );
        let _ = writeln!(
            s,
            "<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">"
        );
        let _ = writeln!(s, "<PointData Scalars=\"pressure\" Vectors=\"velocity\">");
        let _ = write!(
            s,
            "<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">"
        );
        for u in f.u {
            let _ = write!(s, "{:e} {:e} 0 ", u[0], u[1]);
        }
        let _ = writeln!(s, "</DataArray>");
        for (name, v) in [("pressure", f.p), ("density", f.rho)] {
            let _ = write!(
                s,
                "<DataArray type=\"Float64\" Name=\"{name}\" format=\"ascii\">"
            );
            for x in v {
                let _ = write!(s, "{x:e} ");
            }
            let _ = writeln!(s, "</DataArray>");
        }
        let _ = write!(
            s,
            "<DataArray type=\"Int32\" Name=\"wall\" format=\"ascii\">"
        );
        for w in f.wall {
            let _ = write!(s, "{} ", *w as i32);
        }
        let _ = writeln!(s, "</DataArray></PointData>");
        let _ = write!(
            s,
            "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">"
        );
        for x in f.x {
            let _ = write!(s, "{:e} {:e} 0 ", x[0], x[1]);
        }
        let _ = writeln!(s, "</DataArray></Points>");
        let _ = write!(
            s,
            "<Verts><DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">"
        );
        for k in 0..n {
            let _ = write!(s, "{k} ");
        }
        let _ = write!(
            s,
            "</DataArray><DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">"
        );
        for k in 1..=n {
            let _ = write!(s, "{k} ");
        }
        let _ = writeln!(s, "</DataArray></Verts></Piece></PolyData></VTKFile>");
        std::fs::write(self.dir.join(&name), s)?;
        self.frames.push((time, name));
        let mut c = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\"><Collection>\n",
        );
        for (t, file) in &self.frames {
            let _ = writeln!(
                c,
                "<DataSet timestep=\"{t:e}\" part=\"0\" file=\"{file}\"/>"
            );
        }
        c.push_str("</Collection></VTKFile>\n");
        std::fs::write(self.dir.join("particles.pvd"), c)
    }
}

/// A CSV file written row by row (flushed after each).
pub struct Csv {
    file: std::io::BufWriter<std::fs::File>,
}

impl Csv {
    pub fn create(path: &Path, header: &[&str]) -> std::io::Result<Csv> {
        let mut file = std::io::BufWriter::new(std::fs::File::create(path)?);
        writeln!(file, "{}", header.join(","))?;
        file.flush()?;
        Ok(Csv { file })
    }

    pub fn row(&mut self, values: &[f64]) -> std::io::Result<()> {
        let line: Vec<String> = values.iter().map(|v| format!("{v:.10e}")).collect();
        writeln!(self.file, "{}", line.join(","))?;
        self.file.flush()
    }
}
