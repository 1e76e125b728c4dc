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

// Wrench of one face. If JAC, also the 6x3 blocks d(F,M)/d(v), d(w), d(a), d(b), d(c), d(cg).
// Jacobian blocks are [F-rows 0..2 ; M-rows 3..5] as two M3 each.
struct FaceJac {
  M3 Fv, Mv, Fw, Mw, Fa, Ma, Fb, Mb, Fc, Mc, Fg, Mg;
};

template <bool JAC>
inline void face_wrench(V3 a, V3 b, V3 c, V3 v, V3 w, V3 cg, double rho, const Curves& cv,
                        V3& F, V3& M, FaceJac* J) {
  constexpr double kPi = 3.14159265358979323846;
  const V3 e1 = b - a, e2 = c - a;
  const V3 cr = cross(e1, e2);
  const double L = std::sqrt(dot(cr, cr));
  const double A = 0.5 * L;
  const V3 n = (1.0 / L) * cr;
  const V3 r = (1.0 / 3.0) * (a + b + c) - cg;
  const V3 u = -(v + cross(w, r));
  const double s2 = dot(u, u);
  const double se = std::sqrt(s2 + cv.v_eps * cv.v_eps);
  const V3 d = (1.0 / se) * u;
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
  // dG/dc = (Cd_ph d - Cl_ph n) dph/dc
  const V3 h = ph_c * (Cd_ph * d - Cl_ph * n);

  // --- w.r.t. u (n fixed) ---
  // dd/du = (I - d d^T)/se ; dc/du = (n - c d)^T / se
  M3 Pd = (-1.0 / se) * outer(d, d);
  Pd.m[0][0] += 1.0 / se;
  Pd.m[1][1] += 1.0 / se;
  Pd.m[2][2] += 1.0 / se;
  const V3 dc_du = (1.0 / se) * (n - cn * d);
  // dG/du = Cd dd/du + h dc/du ; dk/du = rho A u^T ; dF/du = G dk/du + k dG/du
  const M3 dF_du = outer(G, rho * A * u) + k * (Cd * Pd + outer(h, dc_du));

  // --- w.r.t. n (u fixed): dc/dn = d^T ; dG/dn = h d^T - Cl I ---
  M3 dF_dn = k * outer(h, d);
  dF_dn.m[0][0] -= k * Cl;
  dF_dn.m[1][1] -= k * Cl;
  dF_dn.m[2][2] -= k * Cl;
  // dF/dA = 1/2 rho |u|^2 G ; dA/dcr = n^T/2 ; dn/dcr = (I - n n^T)/L
  M3 Pn = (-1.0 / L) * outer(n, n);
  Pn.m[0][0] += 1.0 / L;
  Pn.m[1][1] += 1.0 / L;
  Pn.m[2][2] += 1.0 / L;
  const M3 dF_dcr = matmul(dF_dn, Pn) + outer((0.5 * rho * s2) * G, 0.5 * n);

  // u = -v + S(r) w - ... : du/dv = -I, du/dw = S(r), du/dr = -S(w)
  J->Fv = -1.0 * dF_du;
  J->Fw = mul_skew_right(dF_du, r);
  const M3 dF_dr = -1.0 * mul_skew_right(dF_du, w);
  // M = r x F : dM = S(r) dF - S(F) dr
  J->Mv = mul_skew_left(r, J->Fv);
  J->Mw = mul_skew_left(r, J->Fw);

  // cr = (b-a)x(c-a): dcr/da = S(c-b), dcr/db = -S(c-a), dcr/dc = S(b-a) ; dr/d(a,b,c) = I/3
  const M3 Fr3 = (1.0 / 3.0) * dF_dr;
  const M3 SF3 = (1.0 / 3.0) * skew(F);
  J->Fa = mul_skew_right(dF_dcr, c - b) + Fr3;
  J->Fb = (-1.0) * mul_skew_right(dF_dcr, e2) + Fr3;
  J->Fc = mul_skew_right(dF_dcr, e1) + Fr3;
  J->Ma = mul_skew_left(r, J->Fa) + (-1.0) * SF3;
  J->Mb = mul_skew_left(r, J->Fb) + (-1.0) * SF3;
  J->Mc = mul_skew_left(r, J->Fc) + (-1.0) * SF3;
  // dr/dcg = -I
  J->Fg = -1.0 * dF_dr;
  J->Mg = mul_skew_left(r, J->Fg) + skew(F);
}

// Sum over faces, eq. (10)-(11). Outputs must be zeroed by the caller when JAC:
// Jnu[6*6], Jv[6*V*3] (index (i*V + vertex)*3 + k), Jcg[6*3].
template <bool JAC>
inline void hull_wrench(const double* verts, int64_t V, const int64_t* faces, int64_t Fn,
                        const double* nu, const double* cg_p, double rho, const Curves& cv,
                        double* wrench, double* Jnu, double* Jv, double* Jcg) {
  const V3 v = v3(nu), w = v3(nu + 3), cg = v3(cg_p);
  V3 Fs{0, 0, 0}, Ms{0, 0, 0};
  FaceJac J;
  for (int64_t f = 0; f < Fn; ++f) {
    const int64_t ia = faces[3 * f], ib = faces[3 * f + 1], ic = faces[3 * f + 2];
    V3 F, M;
    face_wrench<JAC>(v3(verts + 3 * ia), v3(verts + 3 * ib), v3(verts + 3 * ic), v, w, cg, rho,
                     cv, F, M, &J);
    Fs = Fs + F;
    Ms = Ms + M;
    if (JAC) {
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
          Jnu[i * 6 + j] += J.Fv.m[i][j];
          Jnu[i * 6 + 3 + j] += J.Fw.m[i][j];
          Jnu[(i + 3) * 6 + j] += J.Mv.m[i][j];
          Jnu[(i + 3) * 6 + 3 + j] += J.Mw.m[i][j];
          Jcg[i * 3 + j] += J.Fg.m[i][j];
          Jcg[(i + 3) * 3 + j] += J.Mg.m[i][j];
          Jv[(i * V + ia) * 3 + j] += J.Fa.m[i][j];
          Jv[(i * V + ib) * 3 + j] += J.Fb.m[i][j];
          Jv[(i * V + ic) * 3 + j] += J.Fc.m[i][j];
          Jv[((i + 3) * V + ia) * 3 + j] += J.Ma.m[i][j];
          Jv[((i + 3) * V + ib) * 3 + j] += J.Mb.m[i][j];
          Jv[((i + 3) * V + ic) * 3 + j] += J.Mc.m[i][j];
        }
      }
    }
  }
  wrench[0] = Fs.x;
  wrench[1] = Fs.y;
  wrench[2] = Fs.z;
  wrench[3] = Ms.x;
  wrench[4] = Ms.y;
  wrench[5] = Ms.z;
}

}  // namespace auv
