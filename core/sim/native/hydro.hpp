// Per-triangle lift/drag hull model, paper eqs. (6)-(11) as DESIGN.md §5 writes them,
// with its Jacobians w.r.t. nu, the vertices and the CG derived by hand.
//
// Per face (vertices a, b, c; outward normal by the right-hand rule a->b->c):
//   cr = (b-a) x (c-a),  L = |cr|,  A = L/2,  n = cr/L
//   r  = (a+b+c)/3 - cg                          x_rel
//   u  = -(v + w x r)                            v_rel with v_fluid = 0
//   se = sqrt(|u|^2 + eps^2),  d = u/se          smooth guard at |u| -> 0
//   c  = n.d,  ct = (1-delta) c                  smooth clamp inside acos's domain
//   ph = (acos(ct) - pi/2)/(pi/2) = -(2/pi) asin(ct)          normalised angle
//   Cd = Bd(|ph|),  Cl = Bl(ph)                  cubic Bernstein, eqs. (8)-(9)
//   F  = 1/2 rho A |u|^2 (Cd d - Cl n)           eqs. (6)-(7)
//   M  = r x F                                   eq. (11)
#pragma once
#include <cmath>
#include <cstdint>

#include "vec3.hpp"

#if defined(__GNUC__)
#define AUV_INLINE __attribute__((always_inline)) inline
#else
#define AUV_INLINE inline
#endif

namespace auv {

// Layout of the `curves` array: cd[4], cl[4], v_eps, clamp.
struct Curves {
  double cd[4];
  double cl[4];
  double v_eps;  // eps of the |v_rel| guard (m/s)
  double clamp;  // delta of the n.d clamp
};
constexpr int kCurvesLen = 10;

inline Curves curves_from(const double* p) {
  Curves c;
  for (int k = 0; k < 4; ++k) {
    c.cd[k] = p[k];
    c.cl[k] = p[4 + k];
  }
  c.v_eps = p[8];
  c.clamp = p[9];
  return c;
}

// B(t) = sum_k b_k C(3,k) t^k (1-t)^(3-k) and dB/dt.
inline void bernstein3(const double b[4], double t, double& val, double& der) {
  const double s = 1.0 - t;
  val = b[0] * s * s * s + 3.0 * b[1] * t * s * s + 3.0 * b[2] * t * t * s + b[3] * t * t * t;
  der = 3.0 * ((b[1] - b[0]) * s * s + 2.0 * (b[2] - b[1]) * t * s + (b[3] - b[2]) * t * t);
}

// Derivatives of one face's force w.r.t. its local variables u (= v_rel) and cr (= (b-a)x(c-a)).
struct FaceJac {
  M3 Fu, Fcr;
};

template <bool JAC>
AUV_INLINE void face_wrench(V3 a, V3 b, V3 c, V3 v, V3 w, V3 cg, double rho, const Curves& cv,
                        V3& F, V3& M, FaceJac* J) {
  constexpr double kPi = 3.14159265358979323846;
  const V3 e1 = b - a, e2 = c - a;
  const V3 cr = cross(e1, e2);
  const double L = std::sqrt(dot(cr, cr));
  const double inv_L = 1.0 / L;
  const double A = 0.5 * L;
  const V3 n = inv_L * cr;
  const V3 r = (1.0 / 3.0) * (a + b + c) - cg;
  const V3 u = -(v + cross(w, r));
  const double s2 = dot(u, u);
  const double se = std::sqrt(s2 + cv.v_eps * cv.v_eps);
  const double inv_se = 1.0 / se;
  const V3 d = inv_se * u;
  const double cn = dot(n, d);
  const double ct = (1.0 - cv.clamp) * cn;
  const double ph = -(2.0 / kPi) * std::asin(ct);
  const double t = std::fabs(ph);
  double Cd, Cd_t, Cl, Cl_ph;
  bernstein3(cv.cd, t, Cd, Cd_t);
  bernstein3(cv.cl, ph, Cl, Cl_ph);
  const double k = 0.5 * rho * A * s2;
  const V3 G = Cd * d - Cl * n;  // F = k G
  F = k * G;
  M = cross(r, F);
  if (!JAC) return;

  // d ph / d c = -(2/pi)(1-delta)/sqrt(1-ct^2)
  const double ph_c = -(2.0 / kPi) * (1.0 - cv.clamp) / std::sqrt(1.0 - ct * ct);
  // d Cd/d ph = sign(ph) Bd'(|ph|)   (Bd'(0) = 0 for the presets, so no kink at 0)
  const double Cd_ph = (ph > 0 ? 1.0 : (ph < 0 ? -1.0 : 0.0)) * Cd_t;
  // h = dG/dc = (Cd_ph d - Cl_ph n) dph/dc
  const V3 h = ph_c * (Cd_ph * d - Cl_ph * n);

  // w.r.t. u (n fixed): dd/du = (I - d d^T)/se, dc/du = (n - c d)^T/se, dk/du = rho A u^T,
  // dF/du = G (dk/du) + k (Cd dd/du + h dc/du)
  const V3 dc_du = inv_se * (n - cn * d);
  const double kCd_se = k * Cd * inv_se;
  const V3 kCd_d = kCd_se * d;
  const V3 rAu = (rho * A) * u;
  M3 Fu;
  for (int i = 0; i < 3; ++i) {
    const double Gi = comp(G, i), hi = k * comp(h, i), di = comp(kCd_d, i);
    Fu.m[i][0] = Gi * rAu.x + hi * dc_du.x - di * d.x;
    Fu.m[i][1] = Gi * rAu.y + hi * dc_du.y - di * d.y;
    Fu.m[i][2] = Gi * rAu.z + hi * dc_du.z - di * d.z;
    Fu.m[i][i] += kCd_se;
  }
  // w.r.t. cr: dk/dcr = q n^T and dn/dcr = (I - n n^T)/L with q = k/L = rho |u|^2/4, and
  // dG/dn = h d^T - Cl I; together dF/dcr = q [Cd d n^T + h (d - c n)^T - Cl I]
  const double q = 0.25 * rho * s2;
  const V3 qCd_d = (q * Cd) * d, qh = q * h, dp = d - cn * n;
  M3 Fcr;
  for (int i = 0; i < 3; ++i) {
    const double a1 = comp(qCd_d, i), a2 = comp(qh, i);
    Fcr.m[i][0] = a1 * n.x + a2 * dp.x;
    Fcr.m[i][1] = a1 * n.y + a2 * dp.y;
    Fcr.m[i][2] = a1 * n.z + a2 * dp.z;
    Fcr.m[i][i] -= q * Cl;
  }
  J->Fu = Fu;
  J->Fcr = Fcr;
}

// Sum over faces, eqs. (10)-(11). When JAC the outputs are filled (no need to zero them):
// Jnu[6*6], Jv[6*V*3] (index (i*V + vertex)*3 + k), Jcg[6*3].
// Chain rule per face, from dF/du and dF/dcr:
//   u = -v - w x r:      dF/dv = -dF/du,  dF/dw = dF/du S(r),  dF/dr = -dF/du S(w)
//   cr = (b-a)x(c-a):    dcr/da = S(c-b), dcr/db = S(a-c), dcr/dc = S(b-a);  dr/d(a,b,c) = I/3
//   so dF/da + dF/db + dF/dc = dF/dr (moving the face moves only r)
//   M = r x F:           dM/dX = S(r) dF/dX - S(F) dr/dX
// Returns -1, or the index of the first face of zero area (such faces are skipped).
template <bool JAC>
inline int64_t hull_wrench(const double* verts, int64_t V, const int64_t* faces, int64_t Fn,
                        const double* nu, const double* cg_p, double rho, const Curves& cv,
                        double* wrench, double* Jnu, double* Jv, double* Jcg) {
  const V3 v = v3(nu), w = v3(nu + 3), cg = v3(cg_p);
  V3 Fs{0, 0, 0}, Ms{0, 0, 0};
  FaceJac J;
  int64_t bad = -1;
  M3 SFu = zeros3(), SrFu = zeros3(), SFuSr = zeros3(), SrFuSr = zeros3();  // sums for J_nu
  if (JAC)
    for (int64_t i = 0; i < 18 * V; ++i) Jv[i] = 0.0;
  for (int64_t f = 0; f < Fn; ++f) {
    const int64_t ia = faces[3 * f], ib = faces[3 * f + 1], ic = faces[3 * f + 2];
    const V3 a = v3(verts + 3 * ia), b = v3(verts + 3 * ib), c = v3(verts + 3 * ic);
    const V3 cr0 = cross(b - a, c - a);
    if (!(dot(cr0, cr0) > 0.0)) {
      if (bad < 0) bad = f;
      continue;
    }
    V3 F, M;
    face_wrench<JAC>(a, b, c, v, w, cg, rho, cv, F, M, &J);
    Fs = Fs + F;
    Ms = Ms + M;
    if (!JAC) continue;
    const V3 r = (1.0 / 3.0) * (a + b + c) - cg;
    // J_nu pieces: dF/du, S(r) dF/du, dF/du S(r), S(r) dF/du S(r)
    M3 FuSr;
    for (int i = 0; i < 3; ++i) set_row(FuSr, i, cross(row(J.Fu, i), r));
    SFu = SFu + J.Fu;
    SrFu = SrFu + mul_skew_left(r, J.Fu);
    SFuSr = SFuSr + FuSr;
    SrFuSr = SrFuSr + mul_skew_left(r, FuSr);
    // vertex blocks of F: Da = dF/dcr S(c-b) + dF/dr/3, Db likewise, Dc = dF/dr - Da - Db
    M3 Da, Db, Dc;
    const V3 eA = c - b, eB = a - c;
    for (int i = 0; i < 3; ++i) {
      const V3 g = row(J.Fcr, i);
      const V3 fr = cross(w, row(J.Fu, i));  // row i of dF/dr = -dF/du S(w)
      const V3 fr3 = (1.0 / 3.0) * fr;
      const V3 da = cross(g, eA) + fr3, db = cross(g, eB) + fr3;
      set_row(Da, i, da);
      set_row(Db, i, db);
      set_row(Dc, i, fr - da - db);
    }
    // vertex blocks of M: S(r) D - S(F)/3
    const M3 SF3 = (1.0 / 3.0) * skew(F);
    const M3 MA = mul_skew_left(r, Da), MB = mul_skew_left(r, Db), MC = mul_skew_left(r, Dc);
    // accumulate into J_v[i][vertex][k]
    double* pa = Jv + 3 * ia;
    double* pb = Jv + 3 * ib;
    double* pc = Jv + 3 * ic;
    const int64_t rs = 3 * V;  // stride between output rows i
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        pa[i * rs + j] += Da.m[i][j];
        pb[i * rs + j] += Db.m[i][j];
        pc[i * rs + j] += Dc.m[i][j];
        pa[(3 + i) * rs + j] += MA.m[i][j] - SF3.m[i][j];
        pb[(3 + i) * rs + j] += MB.m[i][j] - SF3.m[i][j];
        pc[(3 + i) * rs + j] += MC.m[i][j] - SF3.m[i][j];
      }
  }
  wrench[0] = Fs.x;
  wrench[1] = Fs.y;
  wrench[2] = Fs.z;
  wrench[3] = Ms.x;
  wrench[4] = Ms.y;
  wrench[5] = Ms.z;
  if (!JAC) return bad;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      Jnu[i * 6 + j] = -SFu.m[i][j];         // dF/dv
      Jnu[i * 6 + 3 + j] = SFuSr.m[i][j];    // dF/dw
      Jnu[(i + 3) * 6 + j] = -SrFu.m[i][j];  // dM/dv
      Jnu[(i + 3) * 6 + 3 + j] = SrFuSr.m[i][j];  // dM/dw
    }
  // dr/dcg = -I and translation invariance give J_cg = -sum over vertices of J_v
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 3; ++j) {
      double t = 0.0;
      for (int64_t p = 0; p < V; ++p) t += Jv[(i * V + p) * 3 + j];
      Jcg[i * 3 + j] = -t;
    }
  return bad;
}

}  // namespace auv
