//! A small dense solver: the naive reference for tests and the 1-D wall-offset problem.

/// Gaussian elimination with partial pivoting on an augmented n × (n+1) matrix.
pub fn gauss_solve(mut a: Vec<Vec<f64>>) -> Vec<f64> {
    let n = a.len();
    for p in 0..n {
        let piv = (p..n)
            .max_by(|&x, &y| a[x][p].abs().total_cmp(&a[y][p].abs()))
            .expect("non-empty");
        a.swap(p, piv);
        let (top, rest) = a.split_at_mut(p + 1);
        let pivot_row = &top[p];
        for row in rest.iter_mut() {
            let f = row[p] / pivot_row[p];
            if f != 0.0 {
                for c in p..=n {
                    row[c] -= f * pivot_row[c];
                }
            }
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|c| a[r][c] * x[c]).sum();
        x[r] = (a[r][n] - s) / a[r][r];
    }
    x
}
