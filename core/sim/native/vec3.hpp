// Plain 3-vectors and 3x3 matrices (row-major) for the hydrodynamics and dynamics kernels.
#pragma once
#include <cmath>

namespace auv {

// A 3-vector of T: T = double, or a pack of lanes (one per face) for the hydro kernel.
template <class T>
struct Vec3 {
  T x, y, z;
};
using V3 = Vec3<double>;

inline V3 v3(const double* p) { return {p[0], p[1], p[2]}; }
template <class T>
inline Vec3<T> operator+(Vec3<T> a, Vec3<T> b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
template <class T>
inline Vec3<T> operator-(Vec3<T> a, Vec3<T> b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
template <class T>
inline Vec3<T> operator-(Vec3<T> a) { return {-a.x, -a.y, -a.z}; }
template <class S, class T>
inline Vec3<T> operator*(S s, Vec3<T> a) { return {s * a.x, s * a.y, s * a.z}; }
template <class T>
inline T dot(Vec3<T> a, Vec3<T> b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class T>
inline Vec3<T> cross(Vec3<T> a, Vec3<T> b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double comp(V3 a, int i) { return i == 0 ? a.x : (i == 1 ? a.y : a.z); }

// 3x3 matrix, m[i][j] = row i, column j.
struct M3 {
  double m[3][3];
};

inline M3 zeros3() { return M3{{{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}}; }
inline M3 outer(V3 a, V3 b) {
  return M3{{{a.x * b.x, a.x * b.y, a.x * b.z},
             {a.y * b.x, a.y * b.y, a.y * b.z},
             {a.z * b.x, a.z * b.y, a.z * b.z}}};
}
inline V3 row(const M3& A, int i) { return {A.m[i][0], A.m[i][1], A.m[i][2]}; }
inline void set_row(M3& A, int i, V3 r) {
  A.m[i][0] = r.x;
  A.m[i][1] = r.y;
  A.m[i][2] = r.z;
}
inline V3 col(const M3& A, int j) { return {A.m[0][j], A.m[1][j], A.m[2][j]}; }
inline void set_col(M3& A, int j, V3 c) {
  A.m[0][j] = c.x;
  A.m[1][j] = c.y;
  A.m[2][j] = c.z;
}
inline M3 operator+(const M3& A, const M3& B) {
  M3 C;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) C.m[i][j] = A.m[i][j] + B.m[i][j];
  return C;
}
inline M3 operator*(double s, const M3& A) {
  M3 C;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) C.m[i][j] = s * A.m[i][j];
  return C;
}
inline M3 matmul(const M3& A, const M3& B) {
  M3 C;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      C.m[i][j] = A.m[i][0] * B.m[0][j] + A.m[i][1] * B.m[1][j] + A.m[i][2] * B.m[2][j];
  return C;
}
inline V3 matvec(const M3& A, V3 x) {
  return {A.m[0][0] * x.x + A.m[0][1] * x.y + A.m[0][2] * x.z,
          A.m[1][0] * x.x + A.m[1][1] * x.y + A.m[1][2] * x.z,
          A.m[2][0] * x.x + A.m[2][1] * x.y + A.m[2][2] * x.z};
}
inline V3 matTvec(const M3& A, V3 x) {  // A^T x
  return {A.m[0][0] * x.x + A.m[1][0] * x.y + A.m[2][0] * x.z,
          A.m[0][1] * x.x + A.m[1][1] * x.y + A.m[2][1] * x.z,
          A.m[0][2] * x.x + A.m[1][2] * x.y + A.m[2][2] * x.z};
}
// A S(x), with S(x) y = x × y: row i of the product is row_i(A) × x.
inline M3 mul_skew_right(const M3& A, V3 x) {
  M3 C;
  for (int i = 0; i < 3; ++i) set_row(C, i, cross(row(A, i), x));
  return C;
}
// S(x) A: column j of the product is x × col_j(A).
inline M3 mul_skew_left(V3 x, const M3& A) {
  M3 C;
  for (int j = 0; j < 3; ++j) set_col(C, j, cross(x, col(A, j)));
  return C;
}
// S(x) as a matrix.
inline M3 skew(V3 x) { return M3{{{0, -x.z, x.y}, {x.z, 0, -x.x}, {-x.y, x.x, 0}}}; }

}  // namespace auv
