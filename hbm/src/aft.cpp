#include "aft.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/core.h>

#include "wri/core/backlash.hpp"
#include "wri/core/bouc_wen.hpp"
#include "wri/core/dahl.hpp"
#include "wri/core/masing.hpp"

namespace wri::hbm::detail {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kPiAft = 3.14159265358979323846;

void extremes(const double* u, int n, int& i_max, int& i_min) {
  i_max = i_min = 0;
  for (int j = 1; j < n; ++j) {
    if (u[j] > u[i_max]) i_max = j;
    if (u[j] < u[i_min]) i_min = j;
  }
}

// ---------------------------------------------------------------------------------------------
// Masing family: polynomial spring + Jenkins elements, exact on the samples.
class MasingAft final : public AftLaw {
 public:
  MasingAft(const MasingModel& m, double u_s, int n)
      : m_model(m),
        m_us(u_s),
        m_n(n),
        m_h(m.elements().size()),
        m_c0(m.elements().size()),
        m_anchor(m.elements().size()),
        m_slips(m.elements().size()),
        m_slot(static_cast<std::size_t>(n), -1) {
    m_sparse.d.assign(static_cast<std::size_t>(n), 0.0);
    m_sparse.anchors.reserve(SparseTangent::kMaxAnchors);
    // At most one run per element and clamp; reserved so that the march does not allocate.
    m_sparse.runs.reserve(static_cast<std::size_t>(4 * SparseTangent::kMaxAnchors) + 4 * m.elements().size());
    m_last_clamp.assign(m.elements().size(), 0);
    m_stuck.assign(m.elements().size(), 0);
    for (auto* v : {&m_ps_k, &m_ps_y, &m_ps_h}) v->reserve(m.elements().size());
    for (auto* v : {&m_ps_clamped, &m_ps_stuck}) v->reserve(m.elements().size());
    m_ps_open.reserve(m.elements().size());
  }

  const SparseTangent* sparse() const noexcept override { return m_sparse_valid ? &m_sparse : nullptr; }

  bool evaluate(const double* u, double* f, const RowMat* q, RowMat* g) override {
    m_sparse_valid = false;
    if (!g) {
      evaluate_forces(u, f);
      return true;
    }
    if (evaluate_sparse(u, f)) {
      m_sparse_valid = true;
      return true;
    }
    return evaluate_dense(u, f, q, g);
  }

  // The march on the packed slipping elements (setup() leaves them in m_ps_*, element order):
  // every sample updates all of them branch-free, H = clamp(H + k du, -Y, Y); the elements that
  // never slip add their line as one (sum c0 + sum k u). Returns the sum of the slipping H and
  // marks in m_ps_clamped which of them clamped; `changed` when a stuck/clamped state flipped.
  [[gnu::always_inline]] double march_packed(double du, double& k_stuck, bool& changed) {
    const std::size_t ns = m_ps_k.size();
    double* hs = m_ps_h.data();
    const double* ks = m_ps_k.data();
    const double* ys = m_ps_y.data();
    char* cl = m_ps_clamped.data();
    const char* st = m_ps_stuck.data();
    // Four independent partial sums (the sums' latency, not the arithmetic, bounds a sample).
    double f0 = 0.0, f1 = 0.0, f2 = 0.0, f3 = 0.0, s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    int flips = 0;
    auto one = [&](std::size_t q, double& fs, double& ss) __attribute__((always_inline)) {
      const double h = hs[q] + ks[q] * du;
      const bool c = h >= ys[q] || h <= -ys[q];
      const double z = h >= ys[q] ? ys[q] : (h <= -ys[q] ? -ys[q] : h);
      hs[q] = z;
      fs += z;
      ss += c ? 0.0 : ks[q];
      cl[q] = static_cast<char>(c);
      flips += c == static_cast<bool>(st[q]);
    };
    std::size_t q = 0;
    for (; q + 3 < ns; q += 4) {
      one(q, f0, s0);
      one(q + 1, f1, s1);
      one(q + 2, f2, s2);
      one(q + 3, f3, s3);
    }
    for (; q < ns; ++q) one(q, f0, s0);
    f0 += f2;
    f1 += f3;
    s0 += s2;
    s1 += s3;
    k_stuck = s0 + s1;
    changed = flips != 0;
    return f0 + f1;
  }

  // MasingModel::spring_force / spring_slope, the same expressions inline in the march.
  double spring_force(double x) const noexcept {
    const auto& g = m_model.poly();
    return x * (g[0] + x * (g[1] + x * g[2]));
  }
  double spring_slope(double x) const noexcept {
    const auto& g = m_model.poly();
    return g[0] + x * (2.0 * g[1] + 3.0 * g[2] * x);
  }

  // Sum of the never-slipping lines and packing of the slipping elements (clamped at +Y at the
  // maximum, step 0).
  void pack(double& c_never, double& k_never) {
    const auto& el = m_model.elements();
    c_never = k_never = 0.0;
    m_ps_k.clear();
    m_ps_y.clear();
    for (std::size_t i = 0; i < el.size(); ++i) {
      if (m_slips[i]) {
        m_ps_k.push_back(el[i].k);
        m_ps_y.push_back(el[i].slip_force);
      } else {
        c_never += m_c0[i];
        k_never += el[i].k;
      }
    }
    const std::size_t ns = m_ps_k.size();
    m_ps_h.assign(m_ps_y.begin(), m_ps_y.end());
    m_ps_clamped.assign(ns, 1);
    m_ps_stuck.assign(ns, 0);
    m_ps_open.assign(ns, 0);
  }

  // Forces only (no derivative).
  void evaluate_forces(const double* u, double* f) {
    int p = 0, pm = 0;
    extremes(u, m_n, p, pm);
    setup(u, p, pm);
    double c_never = 0.0, k_never = 0.0;
    pack(c_never, k_never);
    double y_sum = 0.0;
    for (double y : m_ps_y) y_sum += y;
    f[p] = m_model.spring_force(u[p]) + (c_never + k_never * u[p]) + y_sum;
    double k_stuck = 0.0;
    bool changed = false;
    for (int step = 1, jp = p, j = p + 1 == m_n ? 0 : p + 1; step < m_n; ++step, jp = j, j = j + 1 == m_n ? 0 : j + 1) {
      const double h = march_packed(u[j] - u[jp], k_stuck, changed);
      f[j] = spring_force(u[j]) + (c_never + k_never * u[j]) + h;
    }
  }

  // Registers anchor sample r; false when there are already kMaxAnchors.
  bool anchor_slot(int r, int& out) {
    int& slot = m_slot[static_cast<std::size_t>(r)];
    if (slot < 0) {
      if (static_cast<int>(m_sparse.anchors.size()) == SparseTangent::kMaxAnchors) return false;
      slot = static_cast<int>(m_sparse.anchors.size());
      m_sparse.anchors.push_back(r);
    }
    out = slot;
    return true;
  }

  // The march with the derivative kept as d and reversal columns; false when more than
  // kMaxAnchors distinct reversal samples occur (then the dense path is used). A slipping element
  // stuck since its clamp at sample r adds k to d and one run to column r from the step it left
  // the clamp to the step it clamps again; an element that never slips and is anchored adds one run
  // over the whole period.
  bool evaluate_sparse(const double* u, double* f) {
    const auto& el = m_model.elements();
    int p = 0, pm = 0;
    extremes(u, m_n, p, pm);
    setup(u, p, pm);
    for (int r : m_sparse.anchors) m_slot[static_cast<std::size_t>(r)] = -1;
    m_sparse.anchors.clear();
    m_sparse.runs.clear();
    double c_never = 0.0, k_never = 0.0;
    pack(c_never, k_never);
    for (std::size_t i = 0; i < el.size(); ++i) {
      if (m_slips[i] || m_anchor[i] < 0) continue;
      int slot = 0;
      if (!anchor_slot(m_anchor[i], slot)) return false;
      m_sparse.runs.push_back({slot, p, m_n, el[i].k});
    }
    const std::size_t ns = m_ps_k.size();
    double y_sum = 0.0;
    for (double y : m_ps_y) y_sum += y;
    f[p] = m_model.spring_force(u[p]) + (c_never + k_never * u[p]) + y_sum;
    m_sparse.d[static_cast<std::size_t>(p)] = m_model.spring_slope(u[p]) + k_never;
    double k_stuck = 0.0;
    bool changed = false;
    for (int step = 1, jp = p, j = p + 1 == m_n ? 0 : p + 1; step < m_n; ++step, jp = j, j = j + 1 == m_n ? 0 : j + 1) {
      const double h = march_packed(u[j] - u[jp], k_stuck, changed);
      if (changed) {
        for (std::size_t q = 0; q < ns; ++q) {
          const bool stuck = !m_ps_clamped[q];
          if (stuck == static_cast<bool>(m_ps_stuck[q])) continue;
          m_ps_stuck[q] = static_cast<char>(stuck);
          if (stuck) {  // left its clamp at the previous sample
            int slot = 0;
            if (!anchor_slot(jp, slot)) return false;
            m_ps_open[q] = static_cast<int>(m_sparse.runs.size());
            m_sparse.runs.push_back({slot, j, step, m_ps_k[q]});  // length: the opening step until closed
          } else {
            SparseTangent::Run& run = m_sparse.runs[static_cast<std::size_t>(m_ps_open[q])];
            run.length = step - run.length;
          }
        }
      }
      f[j] = spring_force(u[j]) + (c_never + k_never * u[j]) + h;
      m_sparse.d[static_cast<std::size_t>(j)] = spring_slope(u[j]) + k_never + k_stuck;
    }
    for (std::size_t q = 0; q < ns; ++q)
      if (m_ps_stuck[q]) {
        SparseTangent::Run& run = m_sparse.runs[static_cast<std::size_t>(m_ps_open[q])];
        run.length = m_n - run.length;
      }
    return true;
  }

  bool evaluate_dense(const double* u, double* f, const RowMat* q, RowMat* g) {
    const auto& el = m_model.elements();
    const std::size_t ne = el.size();
    int p = 0, pm = 0;
    extremes(u, m_n, p, pm);
    setup(u, p, pm);
    constexpr int kSlots = 16;
    int slot_r[kSlots];
    double slot_c[kSlots];
    for (int step = 0; step < m_n; ++step) {
      const int j = (p + step) % m_n;
      const int jp = (j + m_n - 1) % m_n;
      double fj = m_model.spring_force(u[j]);
      double dj = g ? m_model.spring_slope(u[j]) : 0.0;
      if (g) g->row(j).setZero();
      int slots = 0;
      for (std::size_t i = 0; i < ne; ++i) {
        const double k = el[i].k;
        bool clamped = false;
        const double h = march_element(i, step, u[j], u[jp], j, clamped);
        fj += h;
        if (!g || clamped) continue;
        dj += k;
        const int r = m_anchor[i];
        if (r < 0) continue;
        int s = 0;
        while (s < slots && slot_r[s] != r) ++s;
        if (s < slots) {
          slot_c[s] += k;
        } else if (slots < kSlots) {
          slot_r[slots] = r;
          slot_c[slots++] = k;
        } else {
          g->row(j) -= k * q->row(r);  // overflow: rare (many inner reversals)
        }
      }
      f[j] = fj;
      if (!g) continue;
      g->row(j) += dj * q->row(j);
      for (int s = 0; s < slots; ++s) g->row(j) -= slot_c[s] * q->row(slot_r[s]);
    }
    return true;
  }

  // Per element: slips over the period or not; the never-slipping line and its anchor.
  void setup(const double* u, int p, int pm) {
    const auto& el = m_model.elements();
    const double u_max = u[p], u_min = u[pm], span = u_max - u_min;
    for (std::size_t i = 0; i < el.size(); ++i) {
      const double k = el[i].k, y = el[i].slip_force;
      m_slips[i] = k * span > 2.0 * y;
      if (m_slips[i]) {
        m_h[i] = y;       // Masing's rule: at +Y at the global maximum
        m_anchor[i] = p;  // clamped there
        continue;
      }
      // Never slips: the line left by the preload, shifted just enough to stay within +-Y.
      const double hs = std::clamp(k * m_us, -y, y);
      if (hs + k * (u_max - m_us) > y) {
        m_c0[i] = y - k * u_max;
        m_anchor[i] = p;
      } else if (hs + k * (u_min - m_us) < -y) {
        m_c0[i] = -y - k * u_min;
        m_anchor[i] = pm;
      } else {
        m_c0[i] = hs - k * m_us;
        m_anchor[i] = -1;
      }
    }
  }

  // H of element i at march step `step` (sample j, previous sample value u_prev).
  double march_element(std::size_t i, int step, double u_j, double u_prev, int j, bool& clamped) {
    const auto& e = m_model.elements()[i];
    clamped = false;
    if (!m_slips[i]) return m_c0[i] + e.k * u_j;
    double h;
    if (step == 0) {
      h = e.slip_force;
      clamped = true;
    } else {
      h = m_h[i] + e.k * (u_j - u_prev);
      if (h >= e.slip_force) {
        h = e.slip_force;
        clamped = true;
      } else if (h <= -e.slip_force) {
        h = -e.slip_force;
        clamped = true;
      }
    }
    m_h[i] = h;
    if (clamped) m_anchor[i] = j;
    return h;
  }

  bool has_memory() const noexcept override { return !m_model.elements().empty(); }

  // The perturbation of a stuck element is dH_i = k_i (dz - dz(t_c)) since its last clamp at
  // state t_c (0 while clamped), and that of an element that never slips dH_i(0) + k_i (dz - dz(0)).
  // So the force perturbation is kt dz + rho with rho = c_never - sum_a K_a dz(t_a) over the few
  // distinct clamp states t_a that stuck elements hang from (K_a the sum of their k_i): a step
  // costs O(anchors x state) rather than O(elements x state).
  void monodromy(const double* u, double omega, double mass, double damping, double iso,
                 Eigen::MatrixXd& mono) override {
    const auto& el = m_model.elements();
    const Eigen::Index ne = static_cast<Eigen::Index>(el.size()), d = 2 + ne;
    int p = 0, pm = 0;
    extremes(u, m_n, p, pm);
    const double span = u[p] - u[pm];
    const double dt = 2.0 * kPiAft / (omega * m_n);
    const double c1 = 4.0 / (dt * dt), c2 = 4.0 / dt, c3 = 2.0 / dt;
    for (RowVec* v : {&m_dz, &m_dv, &m_acc, &m_unew, &m_accnew, &m_rho, &m_cnever}) v->setZero(d);
    m_hist.resize(m_n + 1, d);
    m_kacc.assign(static_cast<std::size_t>(m_n) + 1, 0.0);
    m_cnt.assign(static_cast<std::size_t>(m_n) + 1, 0);
    m_active.clear();
    m_dz[0] = 1.0;  // columns: perturbations of dz, dz', dH_i at the start (sample p)
    m_dv[1] = 1.0;
    double k_never = 0.0;
    for (Eigen::Index i = 0; i < ne; ++i) {
      const auto si = static_cast<std::size_t>(i);
      m_slips[si] = el[si].k * span > 2.0 * el[si].slip_force;
      m_h[si] = el[si].slip_force;  // clamped at the maximum
      m_last_clamp[si] = 0;
      m_stuck[si] = 0;
      if (!m_slips[si]) {
        m_cnever[2 + i] += 1.0;
        m_cnever[0] -= el[si].k;
        k_never += el[si].k;
      }
    }
    m_hist.row(0) = m_dz;
    // df(0) = spring' dz + sum_i dH_i(0): only the elements that never slip carry a dH_i(0).
    m_rho = m_cnever;
    m_rho[0] += k_never;
    m_acc = (-damping * m_dv - iso * (m_model.spring_slope(u[p]) * m_dz + m_rho)) / mass;
    auto release = [&](std::size_t si, double k) {
      const auto a = static_cast<std::size_t>(m_last_clamp[si]);
      m_kacc[a] -= k;
      if (--m_cnt[a] == 0) {
        auto it = std::find(m_active.begin(), m_active.end(), static_cast<int>(a));
        *it = m_active.back();
        m_active.pop_back();
      }
    };
    for (int step = 0; step < m_n; ++step) {
      const int j = (p + step) % m_n, jn = (p + step + 1) % m_n;
      for (Eigen::Index i = 0; i < ne; ++i) {
        const auto si = static_cast<std::size_t>(i);
        if (!m_slips[si]) continue;
        const double k = el[si].k, y = el[si].slip_force;
        double h = m_h[si] + k * (u[jn] - u[j]);
        bool clamped = false;
        if (h >= y) {
          h = y;
          clamped = true;
        } else if (h <= -y) {
          h = -y;
          clamped = true;
        }
        m_h[si] = h;
        if (jn == p) clamped = true;
        if (clamped) {
          if (m_stuck[si]) release(si, k);
          m_stuck[si] = 0;
          m_last_clamp[si] = step + 1;
        } else if (!m_stuck[si]) {
          const auto a = static_cast<std::size_t>(m_last_clamp[si]);
          if (m_cnt[a]++ == 0) m_active.push_back(static_cast<int>(a));
          m_kacc[a] += k;
          m_stuck[si] = 1;
        }
      }
      double k_stuck = 0.0;  // sum of k_i over the stuck slipping elements
      m_rho = m_cnever;
      for (int a : m_active) {
        const double ka = m_kacc[static_cast<std::size_t>(a)];
        k_stuck += ka;
        m_rho.noalias() -= ka * m_hist.row(a);
      }
      const double kt = m_model.spring_slope(u[jn]) + k_never + k_stuck;
      const double keff = iso * kt + c3 * damping + c1 * mass;
      m_unew = (mass * (c1 * m_dz + c2 * m_dv + m_acc) + damping * (c3 * m_dz + m_dv) - iso * m_rho) / keff;
      m_accnew = c1 * (m_unew - m_dz) - c2 * m_dv - m_acc;
      m_dv += 0.5 * dt * (m_acc + m_accnew);
      m_dz = m_unew;
      m_acc = m_accnew;
      m_hist.row(step + 1) = m_dz;
    }
    // Every slipping element is clamped at the maximum again (dH_i = 0); the others keep their line.
    mono.setZero(d, d);
    mono.row(0) = m_dz;
    mono.row(1) = m_dv;
    for (Eigen::Index i = 0; i < ne; ++i) {
      const auto si = static_cast<std::size_t>(i);
      if (m_slips[si]) continue;
      mono(2 + i, 2 + i) = 1.0;
      mono.row(2 + i) += el[si].k * m_dz;
      mono(2 + i, 0) -= el[si].k;
    }
  }

  // The tangent march from any sample: the march of the H_i from the maximum (as monodromy())
  // gives each slipping element's clamp state at `start`; the stuck ones hang from clamp samples
  // before it, whose deflection perturbations X_a are internal states (one per distinct sample:
  // an element stuck since its clamp at a has dH_i = k_i (dd - X_a)), and the elements that never
  // slip add one state, the sum S of their dH_i (S advances by K_never times the increment of dd).
  // From the maximum there are no X_a, and the map is monodromy()'s with its never-slipping
  // elements summed.
  bool tangent_needs_evaluate() const noexcept override { return false; }
  int tangent_states(const double* u, int start) override {
    const auto& el = m_model.elements();
    const std::size_t ne = el.size();
    int p = 0, pm = 0;
    extremes(u, m_n, p, pm);
    const double span = u[p] - u[pm];
    m_tu = u;
    m_tp = p;
    m_tstart = start;
    m_k_never = 0.0;
    m_has_never = false;
    for (std::size_t i = 0; i < ne; ++i) {
      m_slips[i] = el[i].k * span > 2.0 * el[i].slip_force;
      m_h[i] = el[i].slip_force;
      m_last_clamp[i] = p;
      m_stuck[i] = 0;
      if (!m_slips[i]) {
        m_k_never += el[i].k;
        m_has_never = true;
      }
    }
    for (int j = p; j != start; j = (j + 1) % m_n) march_clamps((j + 1) % m_n, u[(j + 1) % m_n] - u[j], j + 1);
    m_pre.clear();
    for (std::size_t i = 0; i < ne; ++i) {
      if (!m_slips[i] || !m_stuck[i]) continue;
      const int a = m_last_clamp[i] % m_n;
      if (std::find(m_pre.begin(), m_pre.end(), a) == m_pre.end()) m_pre.push_back(a);
    }
    return (m_has_never ? 1 : 0) + static_cast<int>(m_pre.size());
  }

  void tangent_begin(Eigen::Index cols, Eigen::Index offset) override {
    const auto& el = m_model.elements();
    const int npre = static_cast<int>(m_pre.size());
    m_hist.resize(npre + m_n + 1, cols);  // rows after the X_a are written before they are read
    m_hist.topRows(npre).setZero();
    m_sum.setZero(cols);
    Eigen::Index k = offset;
    if (m_has_never) m_sum[k++] = 1.0;
    for (int a = 0; a < npre; ++a) m_hist(a, k++) = 1.0;
    const auto rows = static_cast<std::size_t>(npre + m_n + 1);
    m_need_dd.assign(static_cast<std::size_t>(m_n), 0);
    for (int a : m_pre) m_need_dd[static_cast<std::size_t>((a - m_tstart + m_n) % m_n)] = 1;
    m_kacc.assign(rows, 0.0);
    m_cnt.assign(rows, 0);
    m_active.clear();
    // Anchors become rows of m_hist: the X_a first, then dd at step s in row npre + s.
    for (std::size_t i = 0; i < el.size(); ++i) {
      if (!m_slips[i]) continue;
      if (!m_stuck[i]) {
        m_last_clamp[i] = npre;  // clamped at the start
        continue;
      }
      const int a = m_last_clamp[i] % m_n;
      m_last_clamp[i] = static_cast<int>(std::find(m_pre.begin(), m_pre.end(), a) - m_pre.begin());
      join(i, el[i].k);
    }
  }

  double tangent_start(const RowIn& dd0, RowOut rho) override {
    m_hist.row(static_cast<Eigen::Index>(m_pre.size())) = dd0;
    // S_s - K_never dd_s stays S_0 - K_never dd_0 over the march (S advances with dd): the sparse
    // march's constant part of rho.
    m_sum0 = m_sum - m_k_never * dd0;
    rho = m_sum;
    return m_model.spring_slope(m_tu[m_tstart]) + stuck_part(rho);
  }

  double tangent_predict(int s, const RowIn& dd, RowOut rho) override {
    const int j = (m_tstart + s) % m_n, jn = (j + 1) % m_n;
    march_clamps(jn, m_tu[jn] - m_tu[j], static_cast<int>(m_pre.size()) + s + 1, true);
    rho = m_sum - m_k_never * dd;
    return m_model.spring_slope(m_tu[jn]) + m_k_never + stuck_part(rho);
  }

  void tangent_advance(int s, const RowIn& dd, const RowIn& dd_next) override {
    m_hist.row(static_cast<Eigen::Index>(m_pre.size()) + s + 1) = dd_next;
    m_sum += m_k_never * (dd_next - dd);
  }

  // The sparse march: rho = S_0 - K_never dd_0 - sum_a K_a X_a changes only when an element joins
  // or leaves a clamp group; dd is needed at the samples that stuck elements hang from (joins: the
  // current sample) and at the pre-start anchors' samples (tangent_end()).
  bool tangent_sparse() const noexcept override { return true; }
  int tangent_events(int s) override {
    const int j = (m_tstart + s) % m_n, jn = (j + 1) % m_n;
    m_joined = m_left = false;
    march_clamps(jn, m_tu[jn] - m_tu[j], static_cast<int>(m_pre.size()) + s + 1, true);
    int flags = 0;
    if (m_joined || m_need_dd[static_cast<std::size_t>(s)]) flags |= kTangentNeedsDd;
    if (m_joined || m_left || s == 0) flags |= kTangentRhoChanged;
    return flags;
  }
  void tangent_anchor(int s, const RowIn& dd) override { m_hist.row(static_cast<Eigen::Index>(m_pre.size()) + s) = dd; }
  void tangent_rho(RowOut rho) override {
    rho = m_sum0;
    m_k_stuck = stuck_part(rho);
  }
  double tangent_kt(int s) override {
    const int jn = (m_tstart + s + 1) % m_n;
    return m_model.spring_slope(m_tu[jn]) + m_k_never + m_k_stuck;
  }
  void tangent_close(const RowIn& dd_n) override { m_sum = m_sum0 + m_k_never * dd_n; }

  void tangent_end(Eigen::MatrixXd& mono, Eigen::Index row) const override {
    if (m_has_never) mono.row(row++) = m_sum;
    const auto npre = static_cast<Eigen::Index>(m_pre.size());
    for (int a : m_pre) mono.row(row++) = m_hist.row(npre + (a - m_tstart + m_n) % m_n);
  }

 private:
  // One step of the slipping elements' H to sample jn (increment du): a clamped element (and every
  // one at the maximum) gets anchor `anchor`; with `groups`, stuck elements join or leave the
  // clamp groups of the tangent march.
  void march_clamps(int jn, double du, int anchor, bool groups = false) {
    const auto& el = m_model.elements();
    for (std::size_t i = 0; i < el.size(); ++i) {
      if (!m_slips[i]) continue;
      const double k = el[i].k, y = el[i].slip_force;
      double h = m_h[i] + k * du;
      bool clamped = jn == m_tp;
      if (h >= y) {
        h = y;
        clamped = true;
      } else if (h <= -y) {
        h = -y;
        clamped = true;
      }
      m_h[i] = h;
      if (clamped) {
        if (groups && m_stuck[i]) leave(i, k);
        m_stuck[i] = 0;
        m_last_clamp[i] = anchor;
      } else if (!m_stuck[i]) {
        if (groups) join(i, k);
        m_stuck[i] = 1;
      }
    }
  }
  void join(std::size_t i, double k) {
    m_joined = true;
    const auto a = static_cast<std::size_t>(m_last_clamp[i]);
    if (m_cnt[a]++ == 0) m_active.push_back(static_cast<int>(a));
    m_kacc[a] += k;
  }
  void leave(std::size_t i, double k) {
    m_left = true;
    const auto a = static_cast<std::size_t>(m_last_clamp[i]);
    m_kacc[a] -= k;
    if (--m_cnt[a] == 0) {
      auto it = std::find(m_active.begin(), m_active.end(), static_cast<int>(a));
      *it = m_active.back();
      m_active.pop_back();
    }
  }
  // Subtracts sum_a K_a X_a (the stuck elements' anchors) from rho; returns sum_a K_a.
  double stuck_part(RowOut rho) const {
    double k = 0.0;
    for (int a : m_active) {
      const double ka = m_kacc[static_cast<std::size_t>(a)];
      k += ka;
      rho.noalias() -= ka * m_hist.row(a);
    }
    return k;
  }

  const MasingModel& m_model;
  double m_us;
  int m_n;
  std::vector<double> m_h, m_c0;
  std::vector<int> m_anchor;
  std::vector<char> m_slips;
  std::vector<int> m_slot;  // anchor sample -> index in m_sparse.anchors, -1 when unused
  // The slipping elements packed for the march (element order): k, Y, H, clamped at the current
  // sample, stuck before it, index of the open run.
  std::vector<double> m_ps_k, m_ps_y, m_ps_h;
  std::vector<char> m_ps_clamped, m_ps_stuck;
  std::vector<int> m_ps_open;
  // monodromy(): work rows and the clamp groups
  using RowVec = Eigen::RowVectorXd;
  RowVec m_dz, m_dv, m_acc, m_unew, m_accnew, m_rho, m_cnever;
  RowMat m_hist;
  std::vector<double> m_kacc;
  std::vector<int> m_cnt, m_active, m_last_clamp;
  std::vector<char> m_stuck;
  SparseTangent m_sparse;
  bool m_sparse_valid = false;
  // tangent march
  const double* m_tu = nullptr;
  int m_tp = 0, m_tstart = 0;
  double m_k_never = 0.0;
  bool m_has_never = false;
  std::vector<int> m_pre;  // clamp samples before the start that stuck elements hang from
  RowVec m_sum;            // S
  // sparse march
  RowVec m_sum0;           // S_0 - K_never dd_0
  double m_k_stuck = 0.0;  // sum_a K_a of the current step
  bool m_joined = false, m_left = false;
  std::vector<char> m_need_dd;  // steps whose dd a pre-start anchor's final state reads
};

// ---------------------------------------------------------------------------------------------
// One-state smooth laws. A Flow maps the state across one monotone sample interval:
//   step(z0, u0, u1, d): d = {z1, dz1/dz0, dz1/du0, dz1/du1}
// and gives the force F(z, u) with its partials.
struct StepDerivs {
  double z1 = 0.0, a = 1.0, b = 0.0, c = 0.0;
};

/// Bouc-Wen with n = 1: dz/du = alpha - kappa z on each side of z = 0, kappa = sigma gamma +
/// beta s (sigma = sgn z, s = sgn du). Exact exponential flow, split where z crosses 0.
struct BoucWenExactFlow {
  const BoucWenModel& m;
  double alpha, beta, gamma;
  explicit BoucWenExactFlow(const BoucWenModel& model)
      : m(model), alpha(model.parameters().alpha), beta(model.parameters().beta), gamma(model.parameters().gamma) {}
  void prepare(const double*, int) {}
  static void flow(double z0, double kappa, double alpha, double du, double& z, double& e) {
    if (kappa != 0.0) {
      e = std::exp(-kappa * du);
      const double zs = alpha / kappa;
      z = zs + (z0 - zs) * e;
    } else {
      e = 1.0;
      z = z0 + alpha * du;
    }
  }
  void step(double z0, double u0, double u1, StepDerivs& d) const {
    const double du = u1 - u0;
    if (du == 0.0) {
      d = {z0, 1.0, 0.0, 0.0};
      return;
    }
    const int s = du > 0.0 ? 1 : -1;
    const double sigma = z0 > 0.0 ? 1.0 : (z0 < 0.0 ? -1.0 : double(s));
    const double kap = sigma * gamma + beta * s;
    double z1, e1;
    flow(z0, kap, alpha, du, z1, e1);
    double a = e1;
    if (z0 != 0.0 && z1 * sigma < 0.0) {
      // z reaches 0 after du1 (same sign as du), then continues on the other side.
      double du1 = kap != 0.0 ? -std::log((-alpha / kap) / (z0 - alpha / kap)) / kap : -z0 / alpha;
      if (!(du1 * s >= 0.0)) du1 = 0.0;
      if (du1 * s > du * s) du1 = du;
      const double kap2 = -sigma * gamma + beta * s;
      double e2, e0;
      flow(0.0, kap2, alpha, du - du1, z1, e2);
      e0 = kap != 0.0 ? std::exp(-kap * du1) : 1.0;
      a = e0 * e2;
    }
    d.z1 = z1;
    d.a = a;
    d.c = m.z_rate(z1, s);       // exact flow of an autonomous ODE in u:
    d.b = -m.z_rate(z0, s) * a;  // dz1/du0 = -g(z0) dz1/dz0
  }
  double force(double z, double u) const { return m.force_of(z, u); }
  double fz(double, double u) const { return m.dforce_dz(u); }
  double fu(double z, double u) const { return m.dforce_du(z, u); }
};

/// Bouc-Wen with any n: classical RK4 in u with M = 2^k equal sub-steps per interval, M chosen
/// per evaluation from the largest interval (h |dg/dz| <= 0.2 at the yield force); the
/// derivatives are those of the discrete RK4 map (forward mode in z0 and h).
struct BoucWenRk4Flow {
  const BoucWenModel& m;
  double alpha, beta, gamma, n, h_max;
  int sub = 1;
  explicit BoucWenRk4Flow(const BoucWenModel& model)
      : m(model),
        alpha(model.parameters().alpha),
        beta(model.parameters().beta),
        gamma(model.parameters().gamma),
        n(model.parameters().n) {
    const double z_y = model.parameters().alpha * model.characteristic_displacement();
    const double c_ref = n * std::pow(z_y, n - 1.0) * (std::abs(gamma) + std::abs(beta));
    // RK4's local error (h c)^5 / 120 ~ 3e-6 at h c = 0.2, below the AFT's own sampling error
    // (the reversal peak clipped between samples, ~ (2 pi / N)^2 / 8 = 7.5e-5 at N = 256).
    h_max = 0.2 / c_ref;
  }
  void prepare(const double* u, int nn) {
    double big = 0.0;
    for (int j = 0; j < nn; ++j) big = std::max(big, std::abs(u[(j + 1) % nn] - u[j]));
    sub = 1;
    while (sub < 4096 && big / sub > h_max) sub *= 2;
  }
  // g and dg/dz on a move in direction s
  void rate(double z, int s, double& g, double& gp) const {
    const double az = std::abs(z);
    const double sg = (z == 0.0) ? 0.0 : ((z > 0.0) == (s > 0) ? 1.0 : -1.0);
    const double coef = gamma + beta * sg;
    double p1;  // |z|^(n-1)
    if (n == 2.0)
      p1 = az;
    else if (n == 3.0)
      p1 = az * az;
    else
      p1 = std::pow(az, n - 1.0);
    g = alpha - p1 * az * coef;
    const double sz = z > 0.0 ? 1.0 : (z < 0.0 ? -1.0 : 0.0);
    gp = -n * p1 * sz * coef;
  }
  void step(double z0, double u0, double u1, StepDerivs& d) const {
    const double du = u1 - u0;
    if (du == 0.0) {
      d = {z0, 1.0, 0.0, 0.0};
      return;
    }
    const int s = du > 0.0 ? 1 : -1;
    const double h = du / sub;
    // (value, d/dz0, d/dh)
    double z = z0, zz = 1.0, zh = 0.0;
    for (int k = 0; k < sub; ++k) {
      double g1, p1, g2, p2, g3, p3, g4, p4;
      rate(z, s, g1, p1);
      const double k1 = g1, k1z = p1 * zz, k1h = p1 * zh;
      const double y2 = z + 0.5 * h * k1;
      rate(y2, s, g2, p2);
      const double y2z = zz + 0.5 * h * k1z, y2h = zh + 0.5 * k1 + 0.5 * h * k1h;
      const double k2 = g2, k2z = p2 * y2z, k2h = p2 * y2h;
      const double y3 = z + 0.5 * h * k2;
      rate(y3, s, g3, p3);
      const double y3z = zz + 0.5 * h * k2z, y3h = zh + 0.5 * k2 + 0.5 * h * k2h;
      const double k3 = g3, k3z = p3 * y3z, k3h = p3 * y3h;
      const double y4 = z + h * k3;
      rate(y4, s, g4, p4);
      const double y4z = zz + h * k3z, y4h = zh + k3 + h * k3h;
      const double k4 = g4, k4z = p4 * y4z, k4h = p4 * y4h;
      const double sum = k1 + 2.0 * k2 + 2.0 * k3 + k4;
      z += h / 6.0 * sum;
      zz += h / 6.0 * (k1z + 2.0 * k2z + 2.0 * k3z + k4z);
      zh += sum / 6.0 + h / 6.0 * (k1h + 2.0 * k2h + 2.0 * k3h + k4h);
    }
    d.z1 = z;
    d.a = zz;
    d.c = zh / sub;  // h = (u1 - u0) / sub
    d.b = -d.c;
  }
  double force(double z, double u) const { return m.force_of(z, u); }
  double fz(double, double u) const { return m.dforce_dz(u); }
  double fu(double z, double u) const { return m.dforce_du(z, u); }
};

/// Dahl: F_d relaxes exponentially to d sgn(du) over u_c; exact.
struct DahlFlow {
  const DahlModel& m;
  void prepare(const double*, int) {}
  void step(double z0, double u0, double u1, StepDerivs& d) const {
    const double du = u1 - u0;
    if (du == 0.0) {
      d = {z0, 1.0, 0.0, 0.0};
      return;
    }
    const double s = du > 0.0 ? 1.0 : -1.0;
    const double target = s * m.slip_force();
    const double e = std::exp(-std::abs(du) / m.u_c());
    d.z1 = target + (z0 - target) * e;
    d.a = e;
    d.c = (m.slip_force() - s * d.z1) / m.u_c();
    d.b = -(m.slip_force() - s * z0) / m.u_c() * e;
  }
  double force(double z, double u) const { return m.k() * u + z; }
  double fz(double, double) const { return 1.0; }
  double fu(double, double) const { return m.k(); }
};

template <class Flow>
class OneStateAft final : public AftLaw {
 public:
  OneStateAft(Flow flow, int n)
      : m_flow(std::move(flow)),
        m_n(n),
        m_z(static_cast<std::size_t>(n) + 1),
        m_a(static_cast<std::size_t>(n)),
        m_b(static_cast<std::size_t>(n)),
        m_c(static_cast<std::size_t>(n)) {}

  void reset() noexcept override { m_has_guess = false; }

  bool evaluate(const double* u, double* f, const RowMat* q, RowMat* g) override {
    int p = 0, pm = 0;
    extremes(u, m_n, p, pm);
    m_flow.prepare(u, m_n);
    double z0 = m_has_guess ? m_guess : 0.0;
    bool ok = false;
    double best = std::numeric_limits<double>::infinity();
    for (int it = 0; it < 60; ++it) {
      const double phi = march(u, p, z0);
      const double gap = m_z[static_cast<std::size_t>(m_n)] - z0;
      if (!std::isfinite(gap) || !std::isfinite(phi)) break;
      // Newton on z0 = Phi_N(z0); the plain cycle map where Phi_N' ~ 1. At small amplitude the
      // loop is nearly elastic, 1 - Phi_N' is small and a small gap still means a large error in
      // z0, so the test is on the Newton step, relative to the range of z over the period.
      double zr = std::abs(z0);
      for (int step = 0; step <= m_n; ++step) zr = std::max(zr, std::abs(m_z[static_cast<std::size_t>(step)]));
      const double denom = 1.0 - phi;
      const bool newton = std::abs(denom) > 1e-12;
      const double dz = newton ? gap / denom : gap;
      const double tol = std::max(1e-14, 4.0 * m_n * kEps) * std::max(zr, 1e-300);
      if (std::abs(dz) <= tol) {
        ok = true;
        break;
      }
      if (it > 8 && std::abs(dz) >= best && std::abs(dz) <= 1e4 * tol) {  // rounding floor
        ok = true;
        break;
      }
      best = std::min(best, std::abs(dz));
      z0 += dz;
    }
    if (!ok) {
      m_has_guess = false;
      return false;
    }
    m_guess = z0;
    m_has_guess = true;
    for (int step = 0; step < m_n; ++step) {
      const int j = (p + step) % m_n;
      f[j] = m_flow.force(m_z[static_cast<std::size_t>(step)], u[j]);
    }
    if (g) jacobian(u, p, *q, *g);
    m_p = p;
    return true;
  }

  bool has_memory() const noexcept override { return true; }

  // The tangent march: the state perturbation dw is the one internal state; the step derivatives
  // of the last march (from the maximum) are taken from `start` on, cyclically.
  int tangent_states(const double* u, int start) override {
    m_tu = u;
    m_tstart = start;
    m_ts0 = (start - m_p + m_n) % m_n;
    return 1;
  }
  void tangent_begin(Eigen::Index cols, Eigen::Index offset) override {
    m_tw.setZero(cols);
    m_tw[offset] = 1.0;
  }
  double tangent_start(const RowIn&, RowOut rho) override {
    const double z = m_z[static_cast<std::size_t>(m_ts0)], uu = m_tu[m_tstart];
    rho = m_flow.fz(z, uu) * m_tw;
    return m_flow.fu(z, uu);
  }
  double tangent_predict(int s, const RowIn& dd, RowOut rho) override {
    const auto i = static_cast<std::size_t>((m_ts0 + s) % m_n);
    const int jn = (m_tstart + s + 1) % m_n;
    const double z1 = m_z[i + 1], fu = m_flow.fu(z1, m_tu[jn]), fz = m_flow.fz(z1, m_tu[jn]);
    rho = fz * (m_a[i] * m_tw + m_b[i] * dd);
    return fu + fz * m_c[i];
  }
  void tangent_advance(int s, const RowIn& dd, const RowIn& dd_next) override {
    const auto i = static_cast<std::size_t>((m_ts0 + s) % m_n);
    m_tw = m_a[i] * m_tw + m_b[i] * dd + m_c[i] * dd_next;
  }
  void tangent_end(Eigen::MatrixXd& mono, Eigen::Index row) const override { mono.row(row) = m_tw; }

  void monodromy(const double* u, double omega, double mass, double damping, double iso,
                 Eigen::MatrixXd& mono) override {
    const int p = m_p;
    const double dt = 2.0 * kPiAft / (omega * m_n);
    const double c1 = 4.0 / (dt * dt), c2 = 4.0 / dt, c3 = 2.0 / dt;
    mono = Eigen::MatrixXd::Identity(3, 3);  // rows: dz, dz', dw (internal state)
    Eigen::RowVector3d acc = (-damping * mono.row(1) -
                              iso * (m_flow.fu(m_z[0], u[p]) * mono.row(0) + m_flow.fz(m_z[0], u[p]) * mono.row(2))) /
                             mass;
    for (int step = 0; step < m_n; ++step) {
      const int jn = (p + step + 1) % m_n;
      const auto s = static_cast<std::size_t>(step);
      const double z1 = m_z[s + 1];
      const double fu = m_flow.fu(z1, u[jn]), fz = m_flow.fz(z1, u[jn]);
      // dw1 = a dw + b du0 + c du1; df1 = (fu + fz c) du1 + fz (a dw + b du0)
      const Eigen::RowVector3d rho = fz * (m_a[s] * mono.row(2) + m_b[s] * mono.row(0));
      const double kt = fu + fz * m_c[s];
      const double keff = iso * kt + c3 * damping + c1 * mass;
      const Eigen::RowVector3d u_new = (mass * (c1 * mono.row(0) + c2 * mono.row(1) + acc) +
                                        damping * (c3 * mono.row(0) + mono.row(1)) - iso * rho) /
                                       keff;
      const Eigen::RowVector3d acc_new = c1 * (u_new - mono.row(0)) - c2 * mono.row(1) - acc;
      mono.row(1) += 0.5 * dt * (acc + acc_new);
      mono.row(2) = m_a[s] * mono.row(2) + m_b[s] * mono.row(0) + m_c[s] * u_new;
      mono.row(0) = u_new;
      acc = acc_new;
    }
  }

 private:
  // March one period from sample p with state z0; returns dz_N/dz0.
  double march(const double* u, int p, double z0) {
    m_z[0] = z0;
    double phi = 1.0;
    StepDerivs d;
    for (int step = 0; step < m_n; ++step) {
      const int j = (p + step) % m_n, jn = (p + step + 1) % m_n;
      m_flow.step(m_z[static_cast<std::size_t>(step)], u[j], u[jn], d);
      m_z[static_cast<std::size_t>(step) + 1] = d.z1;
      m_a[static_cast<std::size_t>(step)] = d.a;
      m_b[static_cast<std::size_t>(step)] = d.b;
      m_c[static_cast<std::size_t>(step)] = d.c;
      phi *= d.a;
    }
    return phi;
  }

  // dz_m/dq along the march: w_(m+1) = a_m w_m + b_m Q_j + c_m Q_jn from w_0 = dz_0/dq, with
  // dz_0/dq = w_N(w_0 = 0) / (1 - Phi) from the periodicity z_0 = z_N.
  void jacobian(const double* u, int p, const RowMat& q, RowMat& g) {
    const Eigen::Index nq = q.cols();
    m_w.resize(nq);
    m_w0.resize(nq);
    m_w.setZero();
    double phi = 1.0;
    for (int step = 0; step < m_n; ++step) {
      const int j = (p + step) % m_n, jn = (p + step + 1) % m_n;
      const auto s = static_cast<std::size_t>(step);
      m_w = m_a[s] * m_w + m_b[s] * q.row(j).transpose() + m_c[s] * q.row(jn).transpose();
      phi *= m_a[s];
    }
    m_w0 = m_w / (1.0 - phi);
    m_w = m_w0;
    for (int step = 0; step < m_n; ++step) {
      const int j = (p + step) % m_n, jn = (p + step + 1) % m_n;
      const auto s = static_cast<std::size_t>(step);
      const double z = m_z[s];
      g.row(j) = m_flow.fz(z, u[j]) * m_w.transpose() + m_flow.fu(z, u[j]) * q.row(j);
      m_w = m_a[s] * m_w + m_b[s] * q.row(j).transpose() + m_c[s] * q.row(jn).transpose();
    }
  }

  Flow m_flow;
  int m_n;
  std::vector<double> m_z, m_a, m_b, m_c;
  Eigen::VectorXd m_w, m_w0;
  double m_guess = 0.0;
  bool m_has_guess = false;
  int m_p = 0;
  const double* m_tu = nullptr;  // tangent march
  int m_tstart = 0, m_ts0 = 0;
  Eigen::RowVectorXd m_tw;
};

}  // namespace

namespace {
/// Free play of zero width is its inner model exactly (BacklashModel forwards every call).
const IsolatorModel& unwrapped(const IsolatorModel& model) noexcept {
  const auto* b = dynamic_cast<const BacklashModel*>(&model);
  return b && b->gap() == 0.0 ? unwrapped(*b->inner()) : model;
}
}  // namespace

bool takes_generic_path(const IsolatorModel& model, bool generic) noexcept {
  const IsolatorModel& m = unwrapped(model);
  if (generic) return true;
  return !dynamic_cast<const MasingModel*>(&m) && !dynamic_cast<const BoucWenModel*>(&m) &&
         !dynamic_cast<const DahlModel*>(&m);
}

std::unique_ptr<AftLaw> make_aft_law(const IsolatorModel& outer, double preload_m, int samples, bool generic) {
  if (!outer.hysteresis_law())
    throw std::invalid_argument(
        fmt::format("isolator model '{}' has no time-domain law (a measured k(Z), eta(Z) table?): harmonic balance "
                    "needs a hysteresis law; use the iterative solver or fit a model first",
                    outer.kind()));
  const IsolatorModel& model = unwrapped(outer);
  if (takes_generic_path(model, generic)) {
    const double c = outer.characteristic_displacement();
    const double floor = std::isfinite(c) && c > 0.0 ? 1e-3 * c : 1e-12;
    return make_generic_aft_law(*outer.hysteresis_law(), preload_m, floor, samples);
  }
  if (const auto* ms = dynamic_cast<const MasingModel*>(&model))
    return std::make_unique<MasingAft>(*ms, preload_m, samples);
  if (const auto* bw = dynamic_cast<const BoucWenModel*>(&model)) {
    if (bw->parameters().n == 1.0)
      return std::make_unique<OneStateAft<BoucWenExactFlow>>(BoucWenExactFlow(*bw), samples);
    return std::make_unique<OneStateAft<BoucWenRk4Flow>>(BoucWenRk4Flow(*bw), samples);
  }
  const auto& dahl = dynamic_cast<const DahlModel&>(model);
  return std::make_unique<OneStateAft<DahlFlow>>(DahlFlow{dahl}, samples);
}

}  // namespace wri::hbm::detail
