//! `trajectory.npz`: the kept states as arrays for numpy and pandas users (`np.load`), the same
//! states as `trajectory.csv`: `t` `(T,)` seconds, `x` and `v` `(T, N, d)`, and in a team with
//! headings `headings` `(T, N, 3)` (heading, v, ω), all float64, uncompressed like `np.savez`.

use std::io::{Cursor, Write};

use npyz::WriterBuilder;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipWriter};

use crate::sim::Sample;

/// The part of a kept state that an array holds.
type Part = fn(&Sample) -> &[f64];

/// The archive of `samples` of `robots` robots in `R^dim`, as bytes.
pub fn trajectory_npz(samples: &[Sample], robots: usize, dim: usize) -> std::io::Result<Vec<u8>> {
    let mut zip = ZipWriter::new(Cursor::new(Vec::new()));
    let options = SimpleFileOptions::default().compression_method(CompressionMethod::Stored).large_file(true);
    let kept = samples.len() as u64;
    let state = [kept, robots as u64, dim as u64];
    let drive = [kept, robots as u64, 3];
    let mut arrays: Vec<(&str, &[u64], Part)> = vec![
        ("t", &state[..1], |s| std::slice::from_ref(&s.t)),
        ("x", &state, |s| s.q.as_slice()),
        ("v", &state, |s| s.qd.as_slice()),
    ];
    if samples.first().is_some_and(|s| !s.headings.is_empty()) {
        arrays.push(("headings", &drive, |s| s.headings.as_flattened()));
    }
    for (name, shape, values) in arrays {
        zip.start_file(npyz::npz::file_name_from_array_name(name), options).map_err(std::io::Error::other)?;
        let mut array = npyz::WriteOptions::new().default_dtype().shape(shape).writer(&mut zip).begin_nd()?;
        array.extend(samples.iter().flat_map(|s| values(s).iter().copied()))?;
        array.finish()?;
    }
    let mut bytes = zip.finish().map_err(std::io::Error::other)?.into_inner();
    bytes.flush()?;
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use nalgebra::DVector;

    use super::*;

    #[test]
    fn the_archive_holds_the_states_as_numpy_reads_them() {
        let sample = |t: f64| Sample {
            t,
            q: DVector::from_vec(vec![t, 1.0 + t, 2.0, 3.0]),
            qd: DVector::from_vec(vec![-t, 0.5, 0.25, 0.125]),
            headings: Vec::new(),
        };
        let bytes = trajectory_npz(&[sample(0.0), sample(0.5), sample(1.0)], 2, 2).unwrap();
        let mut zip = zip::ZipArchive::new(Cursor::new(bytes)).unwrap();
        let mut names: Vec<String> = zip.file_names().map(str::to_string).collect();
        names.sort();
        assert_eq!(names, ["t.npy", "v.npy", "x.npy"]);
        let read = |zip: &mut zip::ZipArchive<Cursor<Vec<u8>>>, name: &str| {
            let file = npyz::NpyFile::new(zip.by_name(name).unwrap()).unwrap();
            (file.shape().to_vec(), file.dtype().descr(), file.into_vec::<f64>().unwrap())
        };
        assert_eq!(read(&mut zip, "t.npy"), (vec![3], "'<f8'".to_string(), vec![0.0, 0.5, 1.0]));
        let (shape, _, x) = read(&mut zip, "x.npy");
        assert_eq!((shape, x[4], x[5]), (vec![3, 2, 2], 0.5, 1.5));
        let (_, _, v) = read(&mut zip, "v.npy");
        assert_eq!((v[8], v[11]), (-1.0, 0.125));
    }
}
