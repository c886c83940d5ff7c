#pragma once
// The nonlocal average of the damage driver (docs/theory_material.md §6):
// the damage that acts at a point is the weighted mean of the local damage
// driver over a ball of radius l around it in the reference configuration,
//
//   Dbar_i = min(1, sum_j w_ij D_j),
//   w_ij   = V_j a(|X_i - X_j|) / sum_k V_k a(|X_i - X_k|),
//   a(r)   = (1 - r^2/l^2)^2 for r < l, else 0,
//
// (the bell-shaped weight of Bazant and Jirasek 2002, normalised so that a
// uniform field is unchanged, also at a free surface). The sum runs only over
// points that see each other through the material (not across a notch). The
// weights depend on the reference positions alone and are computed once.

#include <hybeam/core/thread_pool.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace hybeam
{
  class NonlocalAverage
  {
  public:
    using Position = std::array<double, 3>; ///< z = 0 in 2D
    /// Whether the straight segment between two reference positions lies in
    /// the material (false when it crosses a notch).
    using Visible = std::function<bool(const Position &, const Position &)>;

    /// The weights of the rows 0..n_rows-1 over all points (@p positions,
    /// with reference volumes @p volumes; a point of volume 0 takes no part
    /// as a column). Points n_rows.. are columns only (copies of another
    /// MPI rank's points). @p length > 0.
    void
    build(const std::vector<Position> &positions,
          const std::vector<double>   &volumes,
          std::size_t                  n_rows,
          double                       length,
          const Visible               &visible);

    /// out[i] = min(1, sum_j w_ij driver[j]) for the rows b <= i < e; a row
    /// without weights keeps min(1, driver[i]). Rows are independent (any
    /// split over threads gives the same numbers).
    void
    apply(const double *driver, double *out, std::size_t b, std::size_t e) const;
    /// The same for all rows.
    void
    apply(const double *driver, double *out) const
    {
      apply(driver, out, 0, n_rows());
    }

    /// The rows whose average can be non-zero: those with a column whose
    /// driver has been positive at some call (the drivers never decrease,
    /// so the set only grows), and rows without weights. The other rows'
    /// average is exactly 0. Updates the set from @p driver (all columns)
    /// and returns it in increasing order; apply_rows() on it gives the
    /// numbers of apply() on those rows.
    const std::vector<std::uint32_t> &
    active_rows(const double *driver);
    /// apply() for the rows rows[b..e-1].
    void
    apply_rows(const double                     *driver,
               double                           *out,
               const std::vector<std::uint32_t> &rows,
               std::size_t                       b,
               std::size_t                       e) const;

    /// One step's average: the active rows from @p driver, then apply_rows()
    /// on them over the threads of @p team; the other rows of @p out keep
    /// their value (0, as apply() gives them).
    void
    average(const double *driver, double *out, const ThreadTeam &team)
    {
      const auto &rows = active_rows(driver);
      team.parallel_for(
        rows.size(),
        [&](const std::size_t b, const std::size_t e) { apply_rows(driver, out, rows, b, e); },
        256);
    }

    std::size_t
    n_rows() const
    {
      return start.empty() ? 0 : start.size() - 1;
    }
    /// Number of weights (the cost of apply()).
    std::size_t
    n_weights() const
    {
      return column.size();
    }
    double
    length() const
    {
      return radius;
    }

  private:
    double                     radius = 0.;
    std::vector<std::size_t>   start; ///< row i: weights start[i]..start[i+1]-1
    std::vector<std::uint32_t> column;
    std::vector<double>        weight;
    /// Transpose: the rows of column j are row_of[col_start[j]..col_start[j+1]-1].
    std::vector<std::size_t>   col_start;
    std::vector<std::uint32_t> row_of;
    std::vector<unsigned char> seen;   ///< column j had a positive driver
    std::vector<unsigned char> active; ///< row i is in the active set
    std::vector<std::uint32_t> active_list;
  };
} // namespace hybeam
