#pragma once

#include <string>
#include <vector>

namespace hybeam
{
  namespace studies
  {
    /**
     * The velocities a search may evaluate: multiples of a quantum q, the
     * largest power of ten <= tol/10 that also divides --min and --max
     * (down to 1e-9 m/s). Every velocity is rounded to the grid before it
     * is run, so its folder name (v_<velocity>, at most the decimals of q,
     * no trailing zeros) and the value passed to the run are the same
     * number, and a rerun of the same search asks for the same velocities.
     */
    class VelocityGrid
    {
    public:
      VelocityGrid(double v_min, double v_max, double tol);
      double
      round(double v) const;
      /// The velocity with at most the decimals of the quantum and no
      /// trailing zeros, e.g. "37.5", "40".
      std::string
      format(double v) const;
      double
      quantum() const
      {
        return q;
      }

    private:
      double       q        = 1.;
      unsigned int decimals = 0;
    };

    /**
     * The search for the critical velocity between --min (must hold) and
     * --max (must fail): k-section of the bracket [low, high], k interior
     * points a round (k = the number of parallel jobs), until
     * high - low <= tol. Pure logic; the caller runs the velocities.
     *
     * Results may also come from earlier runs found in the search folder
     * (add_result at any time): every known result inside the bracket
     * narrows it before new points are proposed. With several results
     * inside, the bracket becomes [highest holding velocity below the
     * lowest failing one, lowest failing one] (the search assumes failure
     * does not stop as the velocity rises; a non-monotonic outcome shows in
     * the table).
     */
    class BracketSearch
    {
    public:
      enum class Result
      {
        holds,
        fails,
        error,     ///< the run did not complete (exit code != 0)
        unfinished ///< completed without failing, impact not finished by the maximum end time
      };
      enum class State
      {
        ends, ///< --min and --max not known yet
        searching,
        converged,    ///< high - low <= tol
        fails_at_min, ///< no bracket: the run at --min fails already
        holds_at_max, ///< no bracket: the run at --max holds
        error,        ///< a run inside the bracket (or at an end) did not complete
        unfinished    ///< a run inside the bracket (or at an end) is unfinished
      };
      struct Point
      {
        double v;
        Result result;
      };

      BracketSearch(double v_min, double v_max, double tol);

      /// The velocities to run next: the ends first, then up to @p k points
      /// dividing the bracket evenly (fewer if the grid is too coarse).
      /// Empty when the search is finished (state() is not ends/searching).
      std::vector<double>
      next(unsigned int k);
      /// Record a result (the velocity is rounded to the grid).
      void
      add_result(double v, Result r);

      State
      state() const
      {
        return current;
      }
      bool
      finished() const
      {
        return current != State::ends && current != State::searching;
      }
      /// Bracket: highest velocity known to hold, lowest known to fail.
      double
      low() const
      {
        return lo;
      }
      double
      high() const
      {
        return hi;
      }
      /// Midpoint of the bracket (NaN unless converged or searching).
      double
      critical() const;
      /// The velocity whose run did not complete (state error) or is
      /// unfinished (state unfinished).
      double
      error_velocity() const
      {
        return bad_v;
      }
      const std::vector<Point> &
      points() const
      {
        return known;
      }
      const VelocityGrid &
      grid() const
      {
        return velocities;
      }
      double
      tolerance() const
      {
        return tol;
      }
      /// Number of rounds of next() that returned velocities.
      unsigned int
      n_rounds() const
      {
        return rounds;
      }

      static std::string
      to_string(State s);

    private:
      void
      update();
      const Point *
      find(double v) const;

      VelocityGrid       velocities;
      double             v_min, v_max, tol, lo, hi, bad_v;
      State              current = State::ends;
      std::vector<Point> known;
      unsigned int       rounds = 0;
    };
  } // namespace studies
} // namespace hybeam
