// The nonlocal average of the damage driver: weights from a bucket search
// over the reference positions (formulas in include/hybeam/core/nonlocal.h
// and docs/theory_material.md §6).

#include <hybeam/core/nonlocal.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace hybeam
{
  namespace
  {
    /// Points sorted into cubic buckets of edge @p h: the bucket of a point
    /// and, per bucket key, the range of point indices in it.
    struct Buckets
    {
      double                                              h;
      std::array<double, 3>                               lo;
      std::array<std::int64_t, 3>                         n;
      std::vector<std::pair<std::int64_t, std::uint32_t>> sorted; ///< (key, point)

      Buckets(const std::vector<NonlocalAverage::Position> &x,
              const std::vector<double>                    &vol,
              double                                        edge)
        : h(edge)
      {
        lo = {{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
               std::numeric_limits<double>::max()}};
        std::array<double, 3> hi = {{-lo[0], -lo[1], -lo[2]}};
        for (const auto &p : x)
          for (unsigned int d = 0; d < 3; ++d)
            {
              lo[d] = std::min(lo[d], p[d]);
              hi[d] = std::max(hi[d], p[d]);
            }
        for (unsigned int d = 0; d < 3; ++d)
          n[d] = x.empty() ? 1 : std::int64_t((hi[d] - lo[d]) / h) + 1;
        sorted.reserve(x.size());
        for (std::size_t i = 0; i < x.size(); ++i)
          if (vol[i] > 0.)
            sorted.emplace_back(key(cell(x[i])), std::uint32_t(i));
        std::sort(sorted.begin(), sorted.end());
      }

      std::array<std::int64_t, 3>
      cell(const NonlocalAverage::Position &p) const
      {
        std::array<std::int64_t, 3> c;
        for (unsigned int d = 0; d < 3; ++d)
          c[d] = std::min(n[d] - 1, std::max<std::int64_t>(0, std::int64_t((p[d] - lo[d]) / h)));
        return c;
      }

      std::int64_t
      key(const std::array<std::int64_t, 3> &c) const
      {
        return (c[2] * n[1] + c[1]) * n[0] + c[0];
      }

      /// The points of bucket c (none outside the grid).
      template <typename F>
      void
      for_points(const std::array<std::int64_t, 3> &c, const F &f) const
      {
        for (unsigned int d = 0; d < 3; ++d)
          if (c[d] < 0 || c[d] >= n[d])
            return;
        const std::int64_t k = key(c);
        auto               it =
          std::lower_bound(sorted.begin(), sorted.end(), std::make_pair(k, std::uint32_t(0)));
        for (; it != sorted.end() && it->first == k; ++it)
          f(it->second);
      }
    };
  } // namespace

  void
  NonlocalAverage::build(const std::vector<Position> &x,
                         const std::vector<double>   &vol,
                         const std::size_t            n_rows,
                         const double                 length,
                         const Visible               &visible)
  {
    if (!(length > 0.) || x.size() != vol.size() || n_rows > x.size() ||
        x.size() > std::numeric_limits<std::uint32_t>::max())
      throw std::invalid_argument("NonlocalAverage::build: inconsistent arguments");
    radius = length;
    start.assign(n_rows + 1, 0);
    column.clear();
    weight.clear();
    const Buckets                                 buckets(x, vol, length);
    const double                                  l2 = length * length;
    std::vector<std::uint32_t>                    cols;
    std::vector<double>                           ws;
    std::vector<std::pair<std::uint32_t, double>> row;
    for (std::size_t i = 0; i < n_rows; ++i)
      {
        row.clear();
        const auto c = buckets.cell(x[i]);
        for (std::int64_t dz = -1; dz <= 1; ++dz)
          for (std::int64_t dy = -1; dy <= 1; ++dy)
            for (std::int64_t dx = -1; dx <= 1; ++dx)
              buckets.for_points({{c[0] + dx, c[1] + dy, c[2] + dz}}, [&](const std::uint32_t j) {
                double r2 = 0.;
                for (unsigned int d = 0; d < 3; ++d)
                  r2 += (x[i][d] - x[j][d]) * (x[i][d] - x[j][d]);
                if (r2 >= l2)
                  return;
                if (j != i && visible && !visible(x[i], x[j]))
                  return;
                const double a = (1. - r2 / l2) * (1. - r2 / l2);
                row.emplace_back(j, vol[j] * a);
              });
        // Columns in index order: the sum's order does not depend on the
        // buckets.
        std::sort(row.begin(), row.end());
        double sum = 0.;
        for (const auto &cw : row)
          sum += cw.second;
        if (sum > 0.)
          for (const auto &cw : row)
            {
              column.push_back(cw.first);
              weight.push_back(cw.second / sum);
            }
        start[i + 1] = column.size();
      }
    // The transpose, for active_rows().
    col_start.assign(x.size() + 1, 0);
    for (const std::uint32_t j : column)
      ++col_start[j + 1];
    for (std::size_t j = 0; j < x.size(); ++j)
      col_start[j + 1] += col_start[j];
    row_of.assign(column.size(), 0);
    std::vector<std::size_t> fill(col_start.begin(), col_start.end() - 1);
    for (std::size_t i = 0; i < n_rows; ++i)
      for (std::size_t k = start[i]; k < start[i + 1]; ++k)
        row_of[fill[column[k]]++] = std::uint32_t(i);
    seen.assign(x.size(), 0);
    active.assign(n_rows, 0);
    active_list.clear();
    for (std::size_t i = 0; i < n_rows; ++i)
      if (start[i] == start[i + 1])
        {
          active[i] = 1;
          active_list.push_back(std::uint32_t(i));
        }
  }

  const std::vector<std::uint32_t> &
  NonlocalAverage::active_rows(const double *driver)
  {
    bool grown = false;
    for (std::size_t j = 0; j + 1 < col_start.size(); ++j)
      if (!seen[j] && driver[j] > 0.)
        {
          seen[j] = 1;
          for (std::size_t k = col_start[j]; k < col_start[j + 1]; ++k)
            if (!active[row_of[k]])
              {
                active[row_of[k]] = 1;
                active_list.push_back(row_of[k]);
                grown = true;
              }
        }
    if (grown)
      std::sort(active_list.begin(), active_list.end());
    return active_list;
  }

  void
  NonlocalAverage::apply_rows(const double                     *driver,
                              double                           *out,
                              const std::vector<std::uint32_t> &rows,
                              const std::size_t                 b,
                              const std::size_t                 e) const
  {
    for (std::size_t r = b; r < e; ++r)
      apply(driver, out, rows[r], rows[r] + 1);
  }

  void
  NonlocalAverage::apply(const double     *driver,
                         double           *out,
                         const std::size_t b,
                         const std::size_t e) const
  {
    for (std::size_t i = b; i < e; ++i)
      {
        if (start[i] == start[i + 1])
          {
            out[i] = std::min(1., driver[i]);
            continue;
          }
        double s = 0.;
        for (std::size_t k = start[i]; k < start[i + 1]; ++k)
          s += weight[k] * driver[column[k]];
        out[i] = std::min(1., s);
      }
  }
} // namespace hybeam
