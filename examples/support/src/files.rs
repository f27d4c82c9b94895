//! VTK time series (ParaView: open `particles.pvd`) and CSV files.
//!
//! Every file is complete after every write: the collection is rewritten after each frame and
//! the CSV flushed after each row, so a run that stops early leaves readable output. Every I/O
//! error reaches the caller.

use std::fmt::Write as _;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// One output time of a particle set in `D` ≤ 3 dimensions (2D by default).
pub struct Frame<'a, const D: usize = 2> {
    /// Positions.
    pub x: &'a [[f64; D]],
    /// Point data: (name, one value per particle). Written as Float64 arrays.
    pub scalars: &'a [(&'a str, &'a [f64])],
    /// Point data: (name, one D-vector per particle), written as 3-component arrays (zeros
    /// beyond D).
    pub vectors: &'a [(&'a str, &'a [[f64; D]])],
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

    /// The most bytes [`VtkSeries::write`] writes for one 2D frame of `n` particles with
    /// `scalars` scalar and `vectors` vector fields: every number in `{:e}` form takes at most
    /// 24 characters (`-1.2345678901234567e-308`) and a separator, every index at most 20.
    pub fn frame_bytes_bound(n: usize, scalars: usize, vectors: usize) -> u64 {
        const NUMBER: u64 = 25;
        const INDEX: u64 = 21;
        const TAGS: u64 = 1024;
        let per_particle = (scalars as u64 + 2 * vectors as u64 + 2) * NUMBER
            + 2 * (vectors as u64 + 1) // the zero third components
            + 2 // the wall flag
            + 2 * INDEX; // connectivity and offsets
        let arrays = (scalars + vectors) as u64 + 5;
        (n as u64).saturating_mul(per_particle) + arrays * 160 + TAGS
    }

    /// The most bytes of the collection file after `frames` frames.
    pub fn collection_bytes_bound(frames: u64) -> u64 {
        frames.saturating_mul(96) + 128
    }

    /// Writes one frame and rewrites the collection file.
    pub fn write<const D: usize>(&mut self, time: f64, f: &Frame<'_, D>) -> io::Result<()> {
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

/// A point of `D` ≤ 3 components as VTK's three, zero-padded.
fn xyz<const D: usize>(s: &mut String, v: &[f64; D]) -> Result<(), std::fmt::Error> {
    for a in 0..3 {
        match v.get(a) {
            Some(c) => write!(s, "{c:e} ")?,
            None => s.push_str("0 "),
        }
    }
    Ok(())
}

fn polydata<const D: usize>(f: &Frame<'_, D>) -> Result<String, std::fmt::Error> {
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
            xyz(&mut s, u)?;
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
        xyz(&mut s, x)?;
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

    /// Appends one row, every value in the shortest decimal form that reads back to the same
    /// f64 (so that two runs, or a run and another program, compare to the last bit).
    pub fn row(&mut self, values: &[f64]) -> io::Result<()> {
        let line: Vec<String> = values.iter().map(|v| format!("{v:e}")).collect();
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The bound holds for the longest numbers there are and for the driver's field counts.
    #[test]
    fn frames_stay_within_their_bound() {
        let dir = std::env::temp_dir().join(format!("vtk-bound-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let long = -1.234_567_890_123_456_7e-308;
        for n in [0usize, 1, 7, 1000] {
            let x = vec![[long, long]; n];
            let s = vec![long; n];
            let wall = vec![true; n];
            let scalars: Vec<(&str, &[f64])> =
                (0..6).map(|_| ("a_long_field_name", &s[..])).collect();
            let frame = Frame {
                x: &x,
                scalars: &scalars,
                vectors: &[("velocity", &x)],
                wall: &wall,
            };
            let mut series = VtkSeries::new(&dir);
            series.write(1e-300, &frame).unwrap();
            let written = std::fs::metadata(dir.join("frame_0000.vtp")).unwrap().len();
            assert!(
                written <= VtkSeries::frame_bytes_bound(n, 6, 1),
                "{n}: {written}"
            );
            let pvd = std::fs::metadata(dir.join("particles.pvd")).unwrap().len();
            assert!(pvd <= VtkSeries::collection_bytes_bound(1), "{pvd}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
