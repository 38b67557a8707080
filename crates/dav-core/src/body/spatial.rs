//! Three-vectors, 3 x 3 matrices and rigid poses, as fixed-size arrays (the sizes are known,
//! so the compiler unrolls every loop).

pub type Vec3 = [f64; 3];
pub type Mat3 = [[f64; 3]; 3];

#[inline]
pub fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline]
pub fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
pub fn scale(s: f64, a: Vec3) -> Vec3 {
    [s * a[0], s * a[1], s * a[2]]
}

#[inline]
pub fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline]
pub fn mat_vec(m: &Mat3, v: Vec3) -> Vec3 {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}

#[inline]
pub fn transpose(m: &Mat3) -> Mat3 {
    let mut t = [[0.0; 3]; 3];
    for (i, row) in m.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            t[j][i] = *v;
        }
    }
    t
}

#[inline]
pub fn mul_mat(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    c
}

/// A rigid transform: rotation `r` then translation `p` (the 4 x 4 [r p; 0 1]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub r: Mat3,
    pub p: Vec3,
}

impl Pose {
    pub const IDENTITY: Pose = Pose {
        r: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        p: [0.0; 3],
    };

    /// The standard D-H link transform Rz(theta) Tz(d) Tx(a) Rx(alpha) (eq. 2.9 corrected).
    pub fn dh(theta: f64, a: f64, alpha: f64, d: f64) -> Pose {
        let (st, ct) = theta.sin_cos();
        let (sa, ca) = alpha.sin_cos();
        Pose {
            r: [
                [ct, -st * ca, st * sa],
                [st, ct * ca, -ct * sa],
                [0.0, sa, ca],
            ],
            p: [a * ct, a * st, d],
        }
    }

    /// self * other.
    #[inline]
    pub fn compose(&self, other: &Pose) -> Pose {
        Pose {
            r: mul_mat(&self.r, &other.r),
            p: add(mat_vec(&self.r, other.p), self.p),
        }
    }

    /// The z axis (third column of r).
    #[inline]
    pub fn z(&self) -> Vec3 {
        [self.r[0][2], self.r[1][2], self.r[2][2]]
    }

    /// From the first 12 values of a row-major 4 x 4 matrix.
    pub fn from_matrix(m: &[f64]) -> Pose {
        Pose {
            r: [[m[0], m[1], m[2]], [m[4], m[5], m[6]], [m[8], m[9], m[10]]],
            p: [m[3], m[7], m[11]],
        }
    }

    /// Written into a row-major 4 x 4 matrix.
    pub fn write_matrix(&self, out: &mut [f64]) {
        for i in 0..3 {
            out[4 * i..4 * i + 3].copy_from_slice(&self.r[i]);
            out[4 * i + 3] = self.p[i];
        }
        out[12..16].copy_from_slice(&[0.0, 0.0, 0.0, 1.0]);
    }
}
