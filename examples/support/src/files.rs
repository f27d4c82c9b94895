//! VTK time series (ParaView: open `particles.pvd`) and CSV files.
//!
//! Every file is complete after every write: the collection is rewritten after each frame and
//! the CSV flushed after each row, so a run that stops early leaves readable output. Every I/O
//! error reaches the caller.

use std::fmt::Write as _;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// One output time of a 2D particle set.
pub struct Frame<'a> {
    /// Positions.
    pub x: &'a [[f64; 2]],
    /// Point data: (name, one value per particle). Written as Float64 arrays.
    pub scalars: &'a [(&'a str, &'a [f64])],
    /// Point data: (name, one 2-vector per particle), written as 3-component arrays.
    pub vectors: &'a [(&'a str, &'a [[f64; 2]])],
    /// Wall flag per particle (an Int32 array named `wall`).
    pub wall: &'a [bool],
}

/// A series of XML PolyData frames and their `.pvd` collection.
pub struct VtkSeries {
    dir: PathBuf,
    frames: Vec<(f64, String)>,
}

fn fmt_err(_: std::fmt::Error) -> io::Error {
    io::Error::other("formatting failed")
}

impl VtkSeries {
    /// A series in directory `dir` (which must exist).
    pub fn new(dir: &Path) -> VtkSeries {
        VtkSeries {
            dir: dir.to_path_buf(),
            frames: Vec::new(),
        }
    }

    /// Writes one frame and rewrites the collection file.
    pub fn write(&mut self, time: f64, f: &Frame<'_>) -> io::Result<()> {
        let name = format!("frame_{:04}.vtp", self.frames.len());
        let s = polydata(f).map_err(fmt_err)?;
        std::fs::write(self.dir.join(&name), s)?;
        self.frames.push((time, name));
        let mut c = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\"><Collection>\n",
        );
        for (t, file) in &self.frames {
            writeln!(
                c,
                "<DataSet timestep=\"{t:e}\" part=\"0\" file=\"{file}\"/>"
            )
            .map_err(fmt_err)?;
        }
        c.push_str("</Collection></VTKFile>\n");
        std::fs::write(self.dir.join("particles.pvd"), c)
    }
}

fn polydata(f: &Frame<'_>) -> Result<String, std::fmt::Error> {
    let n = f.x.len();
    let mut s = String::with_capacity(n * 96);
    writeln!(s, "<?xml version=\"1.0\"?>")?;
    writeln!(
        s,
        "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\"><PolyData>"
    )?;
    writeln!(
        s,
        "<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">"
    )?;
    writeln!(
        s,
        "<PointData Scalars=\"{}\" Vectors=\"{}\">",
        f.scalars.first().map_or("", |v| v.0),
        f.vectors.first().map_or("", |v| v.0)
    )?;
    for (name, v) in f.vectors {
        write!(
            s,
            "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" format=\"ascii\">"
        )?;
        for u in v.iter() {
            write!(s, "{:e} {:e} 0 ", u[0], u[1])?;
        }
        writeln!(s, "</DataArray>")?;
    }
    for (name, v) in f.scalars {
        write!(
            s,
            "<DataArray type=\"Float64\" Name=\"{name}\" format=\"ascii\">"
        )?;
        for x in v.iter() {
            write!(s, "{x:e} ")?;
        }
        writeln!(s, "</DataArray>")?;
    }
    write!(
        s,
        "<DataArray type=\"Int32\" Name=\"wall\" format=\"ascii\">"
    )?;
    for w in f.wall {
        write!(s, "{} ", *w as i32)?;
    }
    writeln!(s, "</DataArray></PointData>")?;
    write!(
        s,
        "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">"
    )?;
    for x in f.x {
        write!(s, "{:e} {:e} 0 ", x[0], x[1])?;
    }
    writeln!(s, "</DataArray></Points>")?;
    write!(
        s,
        "<Verts><DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">"
    )?;
    for k in 0..n {
        write!(s, "{k} ")?;
    }
    write!(
        s,
        "</DataArray><DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">"
    )?;
    for k in 1..=n {
        write!(s, "{k} ")?;
    }
    writeln!(s, "</DataArray></Verts></Piece></PolyData></VTKFile>")?;
    Ok(s)
}

/// A CSV file written row by row (flushed after each).
pub struct Csv {
    file: io::BufWriter<std::fs::File>,
}

impl Csv {
    /// Creates `path` with the header line.
    pub fn create(path: &Path, header: &[&str]) -> io::Result<Csv> {
        let mut file = io::BufWriter::new(std::fs::File::create(path)?);
        writeln!(file, "{}", header.join(","))?;
        file.flush()?;
        Ok(Csv { file })
    }

    /// Appends one row, every value with 11 significant digits.
    pub fn row(&mut self, values: &[f64]) -> io::Result<()> {
        let line: Vec<String> = values.iter().map(|v| format!("{v:.10e}")).collect();
        writeln!(self.file, "{}", line.join(","))?;
        self.file.flush()
    }

    /// Writes a whole table at once.
    pub fn write(path: &Path, header: &[&str], rows: &[Vec<f64>]) -> io::Result<()> {
        let mut csv = Csv::create(path, header)?;
        for r in rows {
            csv.row(r)?;
        }
        Ok(())
    }
}
