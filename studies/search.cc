#include <hybeam/core/exceptions.h>
#include <hybeam/studies/search.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

namespace hybeam
{
  namespace studies
  {
    VelocityGrid::VelocityGrid(const double v_min, const double v_max, const double tol)
    {
      HYBEAM_CHECK_INPUT(tol > 0 && std::isfinite(tol), "--tol = ", tol,
                         " m/s is not allowed: it must be > 0.");
      int  e       = static_cast<int>(std::floor(std::log10(tol / 10.) + 1e-12));
      auto on_grid = [&](const double v, const int exponent) {
        const double qq = std::pow(10., exponent);
        return std::abs(v / qq - std::round(v / qq)) < 1e-6;
      };
      while (e > -9 && !(on_grid(v_min, e) && on_grid(v_max, e)))
        --e;
      q        = std::pow(10., e);
      decimals = e < 0 ? static_cast<unsigned int>(-e) : 0u;
    }

    double
    VelocityGrid::round(const double v) const
    {
      // Through the decimal text, so that round(v) == strtod(format(v)).
      const double r = std::round(v / q) * q;
      return std::strtod(format(r).c_str(), nullptr);
    }

    std::string
    VelocityGrid::format(const double v) const
    {
      std::ostringstream s;
      s << std::fixed << std::setprecision(decimals) << std::round(v / q) * q;
      std::string t = s.str();
      // Canonical: no trailing zeros, so a velocity has one name whatever
      // the tolerance of the search (v_25, v_27.5).
      if (t.find('.') != std::string::npos)
        {
          t.erase(t.find_last_not_of('0') + 1);
          if (t.back() == '.')
            t.pop_back();
        }
      if (t == "-0")
        t = "0";
      return t;
    }

    BracketSearch::BracketSearch(const double v_min_, const double v_max_, const double tol_)
      : velocities(v_min_, v_max_, tol_)
      , v_min(velocities.round(v_min_))
      , v_max(velocities.round(v_max_))
      , tol(tol_)
      , lo(v_min)
      , hi(v_max)
      , bad_v(std::numeric_limits<double>::quiet_NaN())
    {
      HYBEAM_CHECK_INPUT(v_min_ < v_max_, "--min = ", v_min_, " m/s is not below --max = ", v_max_,
                         " m/s; allowed: --min < --max.");
    }

    const BracketSearch::Point *
    BracketSearch::find(const double v) const
    {
      for (const auto &p : known)
        if (std::abs(p.v - v) < 1e-3 * velocities.quantum())
          return &p;
      return nullptr;
    }

    void
    BracketSearch::add_result(const double v, const Result r)
    {
      const double vr = velocities.round(v);
      if (find(vr))
        return;
      known.push_back({vr, r});
      std::sort(known.begin(), known.end(),
                [](const Point &a, const Point &b) { return a.v < b.v; });
      update();
    }

    void
    BracketSearch::update()
    {
      // From all known results, whatever the order they came in (a run
      // that did not complete may lie outside the bracket that later
      // results give). Converged stays converged (next() may decide it).
      if (current == State::converged)
        return;
      lo             = v_min;
      hi             = v_max;
      bad_v          = std::numeric_limits<double>::quiet_NaN();
      const Point *a = find(v_min), *b = find(v_max);
      if (!a || !b)
        return; // still at the ends
      for (const Point *end : {a, b})
        if (end->result == Result::error || end->result == Result::unfinished)
          {
            current = end->result == Result::error ? State::error : State::unfinished;
            bad_v   = end->v;
            return;
          }
      if (a->result == Result::fails)
        {
          current = State::fails_at_min;
          return;
        }
      if (b->result == Result::holds)
        {
          current = State::holds_at_max;
          return;
        }
      current = State::searching;
      // Narrow with every known result inside the bracket: the lowest
      // failing one is the new high, the highest holding one below it the
      // new low. A run that did not complete, or whose impact did not
      // finish, inside the new bracket stops the search (its outcome is
      // unknown).
      for (const auto &p : known)
        if (p.v > lo && p.v < hi && p.result == Result::fails)
          {
            hi = p.v;
            break;
          }
      for (const auto &p : known)
        if (p.v > lo && p.v < hi && p.result == Result::holds)
          lo = p.v;
      for (const auto &p : known)
        if (p.v > lo && p.v < hi && (p.result == Result::error || p.result == Result::unfinished))
          {
            current = p.result == Result::error ? State::error : State::unfinished;
            bad_v   = p.v;
            return;
          }
      if (hi - lo <= tol * (1 + 1e-9))
        current = State::converged;
    }

    std::vector<double>
    BracketSearch::next(const unsigned int k)
    {
      std::vector<double> v;
      if (current == State::ends)
        {
          for (const double e : {v_min, v_max})
            if (!find(e))
              v.push_back(e);
        }
      else if (current == State::searching)
        {
          // Grid points strictly inside the bracket: at most (hi-lo)/q - 1.
          const double       q      = velocities.quantum();
          const long         n_grid = std::lround((hi - lo) / q) - 1;
          const unsigned int n =
            static_cast<unsigned int>(std::max<long>(1, std::min<long>(std::max(1u, k), n_grid)));
          for (unsigned int i = 1; i <= n; ++i)
            {
              const double x = velocities.round(lo + i * (hi - lo) / (n + 1));
              if (x > lo + 0.5 * q && x < hi - 0.5 * q && !find(x) &&
                  (v.empty() || std::abs(x - v.back()) > 0.5 * q))
                v.push_back(x);
            }
          if (v.empty()) // the grid cannot split the bracket any further
            current = State::converged;
        }
      if (!v.empty())
        ++rounds;
      return v;
    }

    double
    BracketSearch::critical() const
    {
      if (current == State::converged || current == State::searching)
        return 0.5 * (lo + hi);
      return std::numeric_limits<double>::quiet_NaN();
    }

    std::string
    BracketSearch::to_string(const State s)
    {
      switch (s)
        {
          case State::ends:
            return "ends";
          case State::searching:
            return "searching";
          case State::converged:
            return "converged";
          case State::fails_at_min:
            return "no bracket: fails at --min";
          case State::holds_at_max:
            return "no bracket: holds at --max";
          case State::error:
            return "stopped: a run did not complete";
          case State::unfinished:
            return "stopped: an impact did not finish by the maximum end time";
        }
      return "?";
    }
  } // namespace studies
} // namespace hybeam
