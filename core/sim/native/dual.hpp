// Forward-mode dual numbers for the design evaluation (design_eval.hpp): a value and its
// derivatives w.r.t. up to N inputs. Every rule is the textbook one, written next to its op:
//   d(a b) = a db + b da,  d(a/b) = (da - (a/b) db)/b,  d f(a) = f'(a) da.
// N is a compile-time capacity (the entry point picks the smallest that fits n); entries past
// n stay zero. No heap, no global state.
#pragma once
#include <cmath>

namespace auv {

template <int N>
struct Dual {
  double v = 0.0;
  double d[N] = {};
};

template <int N>
inline Dual<N> constant(double v) {
  Dual<N> r;
  r.v = v;
  return r;
}

inline double value(double a) { return a; }
template <int N>
inline double value(const Dual<N>& a) { return a.v; }

template <int N>
inline Dual<N> operator+(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r;
  r.v = a.v + b.v;
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] + b.d[i];
  return r;
}
template <int N>
inline Dual<N> operator-(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r;
  r.v = a.v - b.v;
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] - b.d[i];
  return r;
}
template <int N>
inline Dual<N> operator-(const Dual<N>& a) {
  Dual<N> r;
  r.v = -a.v;
  for (int i = 0; i < N; ++i) r.d[i] = -a.d[i];
  return r;
}
template <int N>
inline Dual<N> operator*(const Dual<N>& a, const Dual<N>& b) {  // d(ab) = a db + b da
  Dual<N> r;
  r.v = a.v * b.v;
  for (int i = 0; i < N; ++i) r.d[i] = a.v * b.d[i] + b.v * a.d[i];
  return r;
}
template <int N>
inline Dual<N> operator/(const Dual<N>& a, const Dual<N>& b) {  // d(a/b) = (da - (a/b) db)/b
  Dual<N> r;
  r.v = a.v / b.v;
  const double ib = 1.0 / b.v;
  for (int i = 0; i < N; ++i) r.d[i] = (a.d[i] - r.v * b.d[i]) * ib;
  return r;
}
template <int N>
inline Dual<N> operator+(const Dual<N>& a, double b) {
  Dual<N> r = a;
  r.v += b;
  return r;
}
template <int N>
inline Dual<N> operator+(double a, const Dual<N>& b) { return b + a; }
template <int N>
inline Dual<N> operator-(const Dual<N>& a, double b) { return a + (-b); }
template <int N>
inline Dual<N> operator-(double a, const Dual<N>& b) {
  Dual<N> r = -b;
  r.v += a;
  return r;
}
template <int N>
inline Dual<N> operator*(const Dual<N>& a, double b) {
  Dual<N> r;
  r.v = a.v * b;
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] * b;
  return r;
}
template <int N>
inline Dual<N> operator*(double a, const Dual<N>& b) { return b * a; }
template <int N>
inline Dual<N> operator/(const Dual<N>& a, double b) { return a * (1.0 / b); }
template <int N>
inline Dual<N> operator/(double a, const Dual<N>& b) {  // d(a/b) = -(a/b²) db
  Dual<N> r;
  r.v = a / b.v;
  const double k = -r.v / b.v;
  for (int i = 0; i < N; ++i) r.d[i] = k * b.d[i];
  return r;
}
template <int N>
inline Dual<N>& operator+=(Dual<N>& a, const Dual<N>& b) {
  a.v += b.v;
  for (int i = 0; i < N; ++i) a.d[i] += b.d[i];
  return a;
}

// f(a) with f(a.v) = fv and f'(a.v) = fd:  d f(a) = f'(a) da
template <int N>
inline Dual<N> chain(const Dual<N>& a, double fv, double fd) {
  Dual<N> r;
  r.v = fv;
  for (int i = 0; i < N; ++i) r.d[i] = fd * a.d[i];
  return r;
}
template <int N>
inline Dual<N> sqrt(const Dual<N>& a) {  // (√a)' = 1/(2√a)
  const double s = std::sqrt(a.v);
  return chain(a, s, 0.5 / s);
}
template <int N>
inline Dual<N> exp(const Dual<N>& a) {  // (e^a)' = e^a
  const double e = std::exp(a.v);
  return chain(a, e, e);
}
template <int N>
inline Dual<N> log10(const Dual<N>& a) {  // (log10 a)' = 1/(a ln 10)
  return chain(a, std::log10(a.v), 1.0 / (a.v * std::log(10.0)));
}
template <int N>
inline Dual<N> cos(const Dual<N>& a) {  // cos' = -sin
  return chain(a, std::cos(a.v), -std::sin(a.v));
}
template <int N>
inline Dual<N> sin(const Dual<N>& a) {  // sin' = cos
  return chain(a, std::sin(a.v), std::cos(a.v));
}
template <int N>
inline Dual<N> pow(const Dual<N>& a, double p) {  // (a^p)' = p a^(p-1)
  return chain(a, std::pow(a.v, p), p * std::pow(a.v, p - 1.0));
}
template <int N>
inline Dual<N> fabs(const Dual<N>& a) {  // |a|' = sign(a) (0 at 0, as torch)
  return chain(a, std::fabs(a.v), a.v > 0 ? 1.0 : (a.v < 0 ? -1.0 : 0.0));
}
// softplus(a) = log(1 + e^(βa))/β, and a itself where βa > threshold (torch's rule);
// softplus' = σ(βa) = 1/(1 + e^(-βa)), 1 past the threshold
template <int N>
inline Dual<N> softplus(const Dual<N>& a, double beta, double threshold) {
  if (beta * a.v > threshold) return a;
  return chain(a, std::log1p(std::exp(beta * a.v)) / beta, 1.0 / (1.0 + std::exp(-beta * a.v)));
}
inline double softplus(double a, double beta, double threshold) {
  return beta * a > threshold ? a : std::log1p(std::exp(beta * a)) / beta;
}

}  // namespace auv
