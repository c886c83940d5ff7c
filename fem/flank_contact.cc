// Penalty contact between the flanks of a notch (docs/theory_fem.md,
// "Notch flank contact").

#include <hybeam/core/exceptions.h>
#include <hybeam/fem/flank_contact.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <tuple>

namespace hybeam
{
  void
  FlankContact::set(std::vector<Node> all_nodes, const std::vector<Segment> &all_segments)
  {
    // An order of the reference positions, not of the keys (dof numbers).
    std::sort(all_nodes.begin(), all_nodes.end(), [](const Node &p, const Node &q) {
      return std::tie(p.notch, p.X[0], p.X[1]) < std::tie(q.notch, q.X[0], q.X[1]);
    });
    nodes = std::move(all_nodes);
    segments.clear();
    max_depth = std::numeric_limits<double>::infinity();
    for (const auto &s : all_segments)
      {
        Seg g;
        g.a     = index_of(s.a);
        g.b     = index_of(s.b);
        g.notch = s.notch;
        g.side  = s.side;
        g.sign  = s.sign;
        segments.push_back(g);
        const auto &A = nodes[g.a].X, &B = nodes[g.b].X;
        max_depth = std::min(max_depth, 0.5 * std::hypot(B[0] - A[0], B[1] - A[1]));
      }
    std::sort(segments.begin(), segments.end(), [](const Seg &p, const Seg &q) {
      return std::tie(p.notch, p.side, p.a, p.b) < std::tie(q.notch, q.side, q.a, q.b);
    });
  }

  std::size_t
  FlankContact::index_of(const std::uint64_t key) const
  {
    for (std::size_t i = 0; i < nodes.size(); ++i)
      if (nodes[i].key == key)
        return i;
    throw std::logic_error(internal::concat("notch flank contact: no node with key ", key));
  }

  double
  FlankContact::forces(const std::vector<std::array<double, 2>> &x,
                       const std::vector<double>                &m,
                       const double                              scale,
                       std::vector<std::array<double, 2>>       &f) const
  {
    f.assign(nodes.size(), {{0., 0.}});
    double energy = 0.;
    for (std::size_t i = 0; i < nodes.size(); ++i)
      {
        // The least deep segment of the other side that node i has passed.
        const Seg *best     = nullptr;
        double     best_gap = 0., best_t = 0.;
        double     best_n[2] = {0., 0.};
        for (const Seg &s : segments)
          {
            if (s.notch != nodes[i].notch || (nodes[i].sides & (1u << s.side)) != 0 || s.a == i ||
                s.b == i)
              continue;
            const double dx = x[s.b][0] - x[s.a][0], dy = x[s.b][1] - x[s.a][1];
            const double len2 = dx * dx + dy * dy;
            if (!(len2 > 0.))
              continue;
            const double rx = x[i][0] - x[s.a][0], ry = x[i][1] - x[s.a][1];
            const double t = (rx * dx + ry * dy) / len2;
            if (t < 0. || t > 1.)
              continue;
            const double len = std::sqrt(len2);
            const double nx = -s.sign * dy / len, ny = s.sign * dx / len;
            const double gap = rx * nx + ry * ny; // < 0: behind the segment
            if (gap >= 0. || -gap > max_depth)
              continue;
            if (best == nullptr || gap > best_gap)
              {
                best      = &s;
                best_gap  = gap;
                best_t    = t;
                best_n[0] = nx;
                best_n[1] = ny;
              }
          }
        if (best == nullptr)
          continue;
        const double k     = scale * m[i];
        const double delta = -best_gap;
        for (unsigned int d = 0; d < 2; ++d)
          {
            const double fd = k * delta * best_n[d];
            f[i][d] += fd;
            f[best->a][d] -= (1. - best_t) * fd;
            f[best->b][d] -= best_t * fd;
          }
        energy += 0.5 * k * delta * delta;
      }
    return energy;
  }
} // namespace hybeam
