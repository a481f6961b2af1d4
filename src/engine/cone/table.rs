//! Lookup tables: values on a regular grid, read back by linear (1-D) or bilinear (2-D)
//! interpolation. Stored as `f32` (relative rounding 6e-8, far below the error budget).

/// `f` sampled at `n` evenly spaced points of `[lo, hi]`, read back by linear interpolation
/// (clamped to the ends).
#[derive(Clone, Debug)]
pub struct Table1 {
    lo: f64,
    /// `(n − 1) / (hi − lo)`.
    scale: f64,
    /// The largest grid coordinate read, just below the last node.
    top: f64,
    values: Vec<f32>,
}

/// `p` clamped to `[0, top]`, NaN to 0: two comparisons, each one `maxsd`/`minsd` (the
/// library's `max`/`min` add NaN handling that the first comparison already gives).
#[inline(always)]
fn clamp_index(p: f64, top: f64) -> f64 {
    let p = if p > 0.0 { p } else { 0.0 };
    if p < top {
        p
    } else {
        top
    }
}

impl Table1 {
    /// Sample `f` at `n ≥ 2` points.
    pub fn new(lo: f64, hi: f64, n: usize, mut f: impl FnMut(f64) -> f64) -> Self {
        let step = (hi - lo) / (n - 1) as f64;
        Table1 {
            lo,
            scale: 1.0 / step,
            top: (n - 1) as f64 - 1e-9,
            values: (0..n).map(|i| f(lo + step * i as f64) as f32).collect(),
        }
    }

    /// The interpolated value at `x`.
    #[inline]
    pub fn at(&self, x: f64) -> f64 {
        // NaN goes to the first entry; the cap just below the last node keeps
        // `i ≤ last − 1` without a second clamp (the weight `t` then stops 1e-9 short of 1).
        let p = clamp_index((x - self.lo) * self.scale, self.top);
        // (`as i32` is one conversion instruction; `p` lies in `[0, last)`.)
        let i = p as i32 as usize;
        let t = p - i as f64;
        let (a, b) = (self.values[i] as f64, self.values[i + 1] as f64);
        a + t * (b - a)
    }

    /// Size in bytes.
    pub fn bytes(&self) -> usize {
        self.values.len() * std::mem::size_of::<f32>()
    }
}

/// `f(x, y)` sampled on an `nx × ny` grid over `[x0, x1] × [y0, y1]`, read back by bilinear
/// interpolation (clamped to the grid).
#[derive(Clone, Debug)]
pub struct Table2 {
    x0: f64,
    y0: f64,
    sx: f64,
    sy: f64,
    nx: usize,
    /// The largest grid coordinates read, just below the last nodes.
    top: (f64, f64),
    /// Row-major, `y` major: `values[j * nx + i] = f(x_i, y_j)`.
    values: Vec<f32>,
}

impl Table2 {
    /// Sample `f` on the grid; `f` is given a whole row `y_j` at a time (`row(y, xs, out)`
    /// fills `out[i] = f(xs[i], y)`), so a builder can integrate along the row once. The
    /// rows are shared out among a few scoped threads (plain threads, not rayon's pool, so
    /// that building a table inside a lazy initialiser never waits on work that needs the
    /// same table); a row's values do not depend on the thread.
    pub fn new(
        (x0, x1, nx): (f64, f64, usize),
        (y0, y1, ny): (f64, f64, usize),
        row: impl Fn(f64, &[f64], &mut [f64]) + Sync,
    ) -> Self {
        let (hx, hy) = ((x1 - x0) / (nx - 1) as f64, (y1 - y0) / (ny - 1) as f64);
        let xs: Vec<f64> = (0..nx).map(|i| x0 + hx * i as f64).collect();
        let mut values = vec![0.0f32; nx * ny];
        // Rows j0.. into `chunk`.
        let build = |j0: usize, chunk: &mut [f32]| {
            let mut out = vec![0.0; nx];
            for (k, values) in chunk.chunks_mut(nx).enumerate() {
                row(y0 + hy * (j0 + k) as f64, &xs, &mut out);
                for (v, &o) in values.iter_mut().zip(&out) {
                    *v = o as f32;
                }
            }
        };
        let threads = std::thread::available_parallelism().map_or(1, |n| n.get().min(8));
        let per = ny.div_ceil(threads);
        let mut unstarted = Vec::new();
        std::thread::scope(|scope| {
            let mut chunks = values.chunks_mut(per * nx).enumerate();
            let first = chunks.next();
            for (i, chunk) in chunks {
                let build = &build;
                let spawned =
                    std::thread::Builder::new().spawn_scoped(scope, move || build(i * per, chunk));
                if spawned.is_err() {
                    unstarted.push(i);
                }
            }
            if let Some((_, chunk)) = first {
                build(0, chunk);
            }
        });
        // The rows of a thread that could not be started, built here.
        for i in unstarted {
            let start = i * per * nx;
            let end = (start + per * nx).min(values.len());
            build(i * per, &mut values[start..end]);
        }
        Table2 {
            x0,
            y0,
            sx: 1.0 / hx,
            sy: 1.0 / hy,
            nx,
            top: ((nx - 1) as f64 - 1e-9, (ny - 1) as f64 - 1e-9),
            values,
        }
    }

    /// The bilinear interpolation at `(x, y)`.
    #[inline]
    pub fn at(&self, x: f64, y: f64) -> f64 {
        // As in `Table1::at`: NaN to the first cell, indices kept below the last node.
        let px = clamp_index((x - self.x0) * self.sx, self.top.0);
        let py = clamp_index((y - self.y0) * self.sy, self.top.1);
        let (i, j) = (px as i32 as usize, py as i32 as usize);
        let (tx, ty) = (px - i as f64, py - j as f64);
        let k = j * self.nx + i;
        // The cell's four corners: one bounds check for the two rows.
        let cell = &self.values[k..k + self.nx + 2];
        let (a, b) = (cell[0] as f64, cell[1] as f64);
        let (c, d) = (cell[self.nx] as f64, cell[self.nx + 1] as f64);
        let top = a + tx * (b - a);
        let bottom = c + tx * (d - c);
        top + ty * (bottom - top)
    }

    /// Size in bytes.
    pub fn bytes(&self) -> usize {
        self.values.len() * std::mem::size_of::<f32>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_is_exact_on_bilinear_functions() {
        let t = Table2::new((0.0, 2.0, 5), (-1.0, 1.0, 3), |y, xs, out| {
            for (o, &x) in out.iter_mut().zip(xs) {
                *o = 1.0 + 2.0 * x - y + 0.5 * x * y;
            }
        });
        for (x, y) in [(0.3, 0.2), (1.7, -0.9), (2.0, 1.0), (0.0, -1.0)] {
            assert!((t.at(x, y) - (1.0 + 2.0 * x - y + 0.5 * x * y)).abs() < 1e-6);
        }
        let l = Table1::new(0.0, 1.0, 11, |x| 3.0 * x);
        assert!((l.at(0.37) - 1.11).abs() < 1e-6);
        assert!((l.at(5.0) - 3.0).abs() < 1e-6);
    }
}
