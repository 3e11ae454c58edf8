#include "verify/enclosure.h"

#include <array>

namespace mdle::verify {

namespace {

/// Forward-mode derivatives over intervals: a value and N directional
/// derivatives. `rough` marks a branch not decided over the box (a comparison,
/// abs at 0, min/max, the atan2 cut): the function may not be C^1 there, so
/// the Taylor remainder and the mean-value form do not apply.
template <int N>
struct Jet {
  Interval v;
  std::array<Interval, N> d{};
  bool rough = false;
  Jet() = default;
  Jet(double c) : v(c) {}  // NOLINT
  explicit Jet(const Interval& c) : v(c) {}
  static Jet Const(const Interval& c, bool rough = false) {
    Jet r(c);
    r.rough = rough;
    return r;
  }
};

template <int N>
Jet<N> operator-(const Jet<N>& a) {
  Jet<N> r(-a.v);
  for (int i = 0; i < N; ++i) r.d[i] = -a.d[i];
  r.rough = a.rough;
  return r;
}
template <int N>
Jet<N> operator+(const Jet<N>& a, const Jet<N>& b) {
  Jet<N> r(a.v + b.v);
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] + b.d[i];
  r.rough = a.rough || b.rough;
  return r;
}
template <int N>
Jet<N> operator-(const Jet<N>& a, const Jet<N>& b) {
  Jet<N> r(a.v - b.v);
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] - b.d[i];
  r.rough = a.rough || b.rough;
  return r;
}
template <int N>
Jet<N> operator*(const Jet<N>& a, const Jet<N>& b) {
  Jet<N> r(a.v * b.v);
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] * b.v + a.v * b.d[i];
  r.rough = a.rough || b.rough;
  return r;
}
template <int N>
Jet<N> operator/(const Jet<N>& a, const Jet<N>& b) {
  Jet<N> r(a.v / b.v);
  for (int i = 0; i < N; ++i) r.d[i] = (a.d[i] - r.v * b.d[i]) / b.v;
  r.rough = a.rough || b.rough;
  return r;
}
// f(a) with f' = fp (an interval over a's value range).
template <int N>
Jet<N> Chain(const Jet<N>& a, const Interval& value, const Interval& fp, bool rough = false) {
  Jet<N> r(value);
  for (int i = 0; i < N; ++i) r.d[i] = fp * a.d[i];
  r.rough = a.rough || rough;
  return r;
}
template <int N>
Jet<N> HullJet(const Jet<N>& a, const Jet<N>& b, const Interval& value) {
  Jet<N> r(value);
  for (int i = 0; i < N; ++i) r.d[i] = Interval::Hull(a.d[i], b.d[i]);
  r.rough = true;
  return r;
}

}  // namespace
}  // namespace mdle::verify

namespace mdle::automata {

template <int N>
struct ScalarTraits<verify::Jet<N>> {
  using J = verify::Jet<N>;
  using I = verify::Interval;
  using S = ScalarTraits<I>;
  static J Constant(double v) { return J(v); }
  static J Bool(bool b) { return J(b ? 1.0 : 0.0); }
  static J Cmp(const I& r, const J& a, const J& b) {
    return J::Const(r, a.rough || b.rough || !r.is_point());
  }
  static J Less(const J& a, const J& b) { return Cmp(S::Less(a.v, b.v), a, b); }
  static J LessEqual(const J& a, const J& b) { return Cmp(S::LessEqual(a.v, b.v), a, b); }
  static J Equal(const J& a, const J& b) { return Cmp(S::Equal(a.v, b.v), a, b); }
  static J NotEqual(const J& a, const J& b) { return Cmp(S::NotEqual(a.v, b.v), a, b); }
  static J And(const J& a, const J& b) { return Cmp(S::And(a.v, b.v), a, b); }
  static J Or(const J& a, const J& b) { return Cmp(S::Or(a.v, b.v), a, b); }
  static J Not(const J& a) { return Cmp(S::Not(a.v), a, a); }
  static J Min(const J& a, const J& b) {
    if (a.v.hi() <= b.v.lo()) return a;
    if (b.v.hi() <= a.v.lo()) return b;
    return HullJet(a, b, verify::Min(a.v, b.v));
  }
  static J Max(const J& a, const J& b) {
    if (a.v.lo() >= b.v.hi()) return a;
    if (b.v.lo() >= a.v.hi()) return b;
    return HullJet(a, b, verify::Max(a.v, b.v));
  }
  static J Sin(const J& a) { return verify::Chain(a, verify::Sin(a.v), verify::Cos(a.v)); }
  static J Cos(const J& a) { return verify::Chain(a, verify::Cos(a.v), -verify::Sin(a.v)); }
  static J Tan(const J& a) {
    const I t = verify::Tan(a.v);
    return verify::Chain(a, t, I(1.0) + verify::Sqr(t));
  }
  static J Atan2(const J& y, const J& x) {
    const bool cut = x.v.lo() <= 0 && y.v.lo() <= 0 && y.v.hi() >= 0;
    J r(verify::Atan2(y.v, x.v));
    const I den = verify::Sqr(x.v) + verify::Sqr(y.v);
    for (int i = 0; i < N; ++i) r.d[i] = (x.v * y.d[i] - y.v * x.d[i]) / den;
    r.rough = x.rough || y.rough || cut;
    return r;
  }
  static J Sqrt(const J& a) {
    const I s = verify::Sqrt(a.v);
    return verify::Chain(a, s, I(1.0) / (I(2.0) * s), a.v.lo() <= 0);
  }
  static J Abs(const J& a) {
    if (a.v.lo() > 0) return a;
    if (a.v.hi() < 0) return -a;
    return verify::HullJet(a, -a, verify::Abs(a.v));
  }
  static J Hypot(const J& a, const J& b) { return Sqrt(a * a + b * b); }
  static J Exp(const J& a) {
    const I e = verify::Exp(a.v);
    return verify::Chain(a, e, e);
  }
  static J Log(const J& a) {
    return verify::Chain(a, verify::Log(a.v), I(1.0) / a.v, a.v.lo() <= 0);
  }
  static J Pow(const J& a, const J& b) {
    const I p = verify::Pow(a.v, b.v);
    bool constant_exponent = b.v.is_point();
    for (int i = 0; i < N && constant_exponent; ++i) constant_exponent = b.d[i].zero();
    if (constant_exponent) {
      const I fp = b.v * verify::Pow(a.v, b.v - I(1.0));
      return verify::Chain(a, p, fp, a.v.lo() <= 0 && !(b.v.lo() >= 2));
    }
    J r(p);
    for (int i = 0; i < N; ++i) r.d[i] = p * (b.d[i] * verify::Log(a.v) + b.v * a.d[i] / a.v);
    r.rough = a.rough || b.rough || a.v.lo() <= 0;
    return r;
  }
};

}  // namespace mdle::automata

namespace mdle::verify {

namespace {

constexpr int kMaxJacobian = 6;

template <typename J>
J Saturate(const J& v, const std::vector<double>& u_max, int j) {
  using S = automata::ScalarTraits<J>;
  if (u_max.empty()) return v;
  const J c = S::Constant(u_max[j]);
  return S::Min(S::Max(v, -c), c);
}

// Strictly inside in every component (the Picard-Lindelof a-priori test).
bool StrictlyInside(const IBox& inner, const IBox& outer) {
  for (std::size_t i = 0; i < inner.size(); ++i)
    if (!(outer[i].lo() < inner[i].lo() && inner[i].hi() < outer[i].hi())) return false;
  return true;
}

IBox Inflate(const IBox& b) {
  IBox r(b.size());
  for (std::size_t i = 0; i < b.size(); ++i) {
    const double e = 0.2 * (b[i].hi() - b[i].lo()) + 1e-13 * (1.0 + b[i].mag());
    r[i] = Interval(b[i].lo() - e, b[i].hi() + e);
  }
  return r;
}

}  // namespace

AtomFlow::AtomFlow(const automata::Program& program, int atom, double alpha, SensorRange sensors,
                   std::vector<double> disturbance)
    : program_(&program),
      atom_(&program.alphabet[atom]),
      alpha_(alpha),
      slots_(*program.model),
      n_(program.model->num_states()),
      m_(program.model->num_controls()) {
  sensor_value_ = sensors == SensorRange::kInfinite
                      ? Interval(std::numeric_limits<double>::infinity())
                      : Interval(0.0, std::numeric_limits<double>::infinity());
  for (const auto& u : atom_->u)
    if (slots_.UsesSensors(u) && !sensor_value_.is_point()) sensors_vary_ = true;
  // The closed forms belong to the built-in classes, never to a declared
  // model that happens to share a name.
  const automata::Model* model = program.model.get();
  kind_ = dynamic_cast<const automata::Unicycle*>(model) != nullptr ? 1
          : dynamic_cast<const automata::Car*>(model) != nullptr   ? 2
                                                                    : 0;
  if (kind_ == 2) {
    for (const auto& [key, value] : program.model->parameters())
      if (key == "wheelbase") wheelbase_ = value;
  }
  bool disturbed = false;
  for (std::size_t j = 0; j < disturbance.size() && static_cast<int>(j) < m_; ++j)
    if (disturbance[j] > 0) disturbed = true;
  if (disturbed) {
    dist_.assign(m_, Interval(0.0));
    for (std::size_t j = 0; j < disturbance.size() && static_cast<int>(j) < m_; ++j)
      dist_[j] = Interval(-disturbance[j], disturbance[j]);
  }
  bool constant = kind_ != 0 && !disturbed;
  for (const auto& u : atom_->u) constant = constant && u.IsConstant();
  if (constant) {
    std::vector<Interval> values(slots_.size, Interval(0.0));
    u_const_.resize(m_);
    for (int j = 0; j < m_; ++j)
      u_const_[j] = Saturate(Interval(alpha_) * atom_->u[j].Evaluate<Interval>(values),
                             program.u_max, j);
    // The car has a closed form when it drives at a fixed steering angle
    // (an arc) or steers standing still (phi linear in t, x, y, theta fixed).
    closed_ = kind_ == 1 || (kind_ == 2 && (u_const_[1].zero() || u_const_[0].zero()));
  }
}

template <typename J>
void AtomFlow::JetField(const std::vector<J>& x, const J& t, std::vector<J>& dxdt,
                        bool disturbed) const {
  std::vector<J> values(slots_.size, J(sensor_value_));
  values[slots_.t] = t;
  for (int i = 0; i < n_; ++i) values[slots_.state + i] = x[i];
  std::vector<J> u(m_);
  for (int j = 0; j < m_; ++j) {
    u[j] = Saturate(J(alpha_) * atom_->u[j].template Evaluate<J>(values), program_->u_max, j);
    if (disturbed && !dist_.empty()) u[j] = u[j] + J(dist_[j]);
  }
  dxdt.assign(n_, J(0.0));
  automata::EvaluateVectorField<J>(*program_->model, x, u, dxdt);
}

void AtomFlow::Controls(const IBox& x, const Interval& t, std::vector<Interval>& u) const {
  std::vector<Interval> values(slots_.size, sensor_value_);
  values[slots_.t] = t;
  for (int i = 0; i < n_; ++i) values[slots_.state + i] = x[i];
  u.resize(m_);
  for (int j = 0; j < m_; ++j)
    u[j] = Saturate(Interval(alpha_) * atom_->u[j].Evaluate<Interval>(values), program_->u_max, j);
  if (!dist_.empty())
    for (int j = 0; j < m_; ++j) u[j] = u[j] + dist_[j];
}

void AtomFlow::Field(const IBox& x, const Interval& t, IBox& dxdt) const {
  JetField<Interval>(x, t, dxdt, true);
}

IBox AtomFlow::Enclose(const IBox& start, double t0, double t1) const {
  MDLE_DEMAND(closed_);
  const Interval T(t0, t1);
  const Interval v = u_const_[0];
  const Interval om = kind_ == 1 ? u_const_[1] : v * Tan(start[3]) / Interval(wheelbase_);
  const Interval& th = start[2];
  const double thc = th.mid();
  const Interval delta = th - Interval(thc);
  // Displacement from heading thc. Form B: the mean of (cos, sin) over the
  // swept headings lies in their range; form A: the circle of radius v/omega,
  // exact by its extreme angles. Both hold; keep their intersection.
  const Interval phi = Interval(thc) + om * Interval(0.0, t1);
  const Interval vt = v * T;
  Interval dx = vt * Cos(phi), dy = vt * Sin(phi);
  if (om.positive() || om.negative()) {
    const Interval R = v / om;
    const Interval theta = Interval(thc) + om * T;
    const Interval ax = R * (Sin(theta) - Sin(Interval(thc)));
    const Interval ay = R * (Cos(Interval(thc)) - Cos(theta));
    if (ax.Intersects(dx) && ay.Intersects(dy)) {
      dx = dx.Intersect(ax);
      dy = dy.Intersect(ay);
    }
  }
  // Any start heading thc + delta: the displacement is rotated by delta.
  if (!delta.zero()) {
    const Interval c = Cos(delta), s = Sin(delta);
    const Interval rx = c * dx - s * dy, ry = s * dx + c * dy;
    dx = rx;
    dy = ry;
  }
  IBox out = start;
  out[0] = start[0] + dx;
  out[1] = start[1] + dy;
  out[2] = th + om * T;
  if (kind_ == 2) out[3] = start[3] + u_const_[1] * T;  // zero unless v is
  return out;
}

AtomFlow::Step AtomFlow::Advance(const IBox& X, double t0, double t1) const {
  Step step;
  const Interval H = Interval(t1) - Interval(t0);
  const Interval H0(0.0, H.hi());
  const Interval T(t0, t1);
  IBox f;
  Field(X, T, f);
  IBox E(n_);
  for (int i = 0; i < n_; ++i) E[i] = X[i] + H0 * f[i];
  E = Inflate(E);
  bool found = false;
  for (int iter = 0; iter < 10; ++iter) {
    Field(E, T, f);
    IBox next(n_);
    for (int i = 0; i < n_; ++i) next[i] = X[i] + H0 * f[i];
    if (StrictlyInside(next, E)) {
      found = true;
      E = next;  // x(s) in E for s in [t0, t1], so also in X + [0, h] F(E)
      break;
    }
    E = Inflate(Hull(next, E));
  }
  if (!found) return step;
  for (const auto& e : E)
    if (!e.is_finite()) return step;
  step.ok = true;
  step.apriori = E;
  // First order: x(t1) = x(t0) + integral of F, the integral in h F(E).
  Field(E, T, f);
  IBox first(n_);
  for (int i = 0; i < n_; ++i) first[i] = X[i] + H * f[i];
  step.next = first;
  if (sensors_vary_ || n_ > kMaxJacobian) return step;

  // Second order, mean-value form: x(t1) in g(xc) + Dg(X)(X - xc) + h^2/2 x''(E),
  // g(x) = x + h F(x, t0).
  using J6 = Jet<kMaxJacobian>;
  std::vector<J6> xj(n_);
  for (int i = 0; i < n_; ++i) {
    xj[i] = J6(X[i]);
    xj[i].d[i] = Interval(1.0);
  }
  std::vector<J6> fj;
  JetField<J6>(xj, J6(Interval(t0)), fj, false);
  using J1 = Jet<1>;
  std::vector<J1> ej(n_);
  for (int i = 0; i < n_; ++i) {
    ej[i] = J1(E[i]);
    ej[i].d[0] = f[i];  // x' in F(E)
  }
  J1 tj(T);
  tj.d[0] = Interval(1.0);
  std::vector<J1> dj;
  JetField<J1>(ej, tj, dj, false);
  for (int i = 0; i < n_; ++i)
    if (fj[i].rough || dj[i].rough) return step;
  // Disturbed: the mean-value form below bounds the undisturbed flow; the
  // disturbed one stays within dev of it (Gronwall: |e|' <= L |e| + c, so
  // |e(h)| <= c h exp(L h)), c = max_i |(B(E) D)_i|, L the max-row-sum norm
  // of the disturbed field's Jacobian over E.
  std::vector<double> dev(n_, 0.0);
  if (!dist_.empty()) {
    // The bound below reads the disturbance through B(x); a model of the
    // general class has none, so it keeps the first-order step above (the
    // field over E with the disturbed controls, sound for any flow).
    if (program_->model->classification() == automata::ModelClass::kGeneral) return step;
    std::vector<J6> ex(n_);
    for (int i = 0; i < n_; ++i) {
      ex[i] = J6(E[i]);
      ex[i].d[i] = Interval(1.0);
    }
    std::vector<J6> gj;
    JetField<J6>(ex, J6(T), gj, true);
    // Componentwise: |e_i(h)| <= h (c_i + row_i D), D the max-norm bound.
    Interval L(0.0);
    std::vector<Interval> rows(n_, Interval(0.0)), cs(n_, Interval(0.0));
    for (int i = 0; i < n_; ++i) {
      if (gj[i].rough) return step;
      for (int k = 0; k < n_; ++k) rows[i] = rows[i] + Interval(gj[i].d[k].mag());
      L = Max(L, rows[i]);
    }
    const auto& b = program_->model->input_matrix();
    Interval c(0.0);
    for (int i = 0; i < n_; ++i) {
      Interval acc(0.0);
      for (int j = 0; j < m_; ++j) acc = acc + b[i * m_ + j].Evaluate<Interval>(E) * dist_[j];
      cs[i] = Interval(acc.mag());
      c = Max(c, cs[i]);
    }
    const Interval D = c * H * Exp(L * H);
    for (int i = 0; i < n_; ++i) {
      const Interval d = H * (cs[i] + rows[i] * D);
      dev[i] = std::min(d.hi(), D.hi());
      if (!std::isfinite(dev[i])) return step;
    }
  }
  IBox xc(n_), fc;
  for (int i = 0; i < n_; ++i) xc[i] = Interval(X[i].mid());
  JetField<Interval>(xc, Interval(t0), fc, false);
  const Interval h2 = Sqr(H) * Interval(0.5);
  for (int i = 0; i < n_; ++i) {
    Interval acc = xc[i] + H * fc[i];
    for (int j = 0; j < n_; ++j) {
      const Interval g = (i == j ? Interval(1.0) : Interval(0.0)) + H * fj[i].d[j];
      acc = acc + g * (X[j] - xc[j]);
    }
    acc = acc + h2 * dj[i].d[0];
    if (dev[i] > 0) acc = acc + Interval(-dev[i], dev[i]);
    if (acc.Intersects(step.next[i])) step.next[i] = step.next[i].Intersect(acc);
  }
  return step;
}

}  // namespace mdle::verify
