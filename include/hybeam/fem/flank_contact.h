#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace hybeam
{
  /**
   * Contact between the two flanks of a notch in the FE body (2D): a notch
   * that a striker or bending closes must not let one flank pass through
   * the other (docs/theory_fem.md, "Notch flank contact").
   *
   * The flanks are polylines of boundary nodes: every surface segment of a
   * notch (a face, or for Q2 half a face) belongs to the side of the notch
   * axis its reference midpoint lies on. A node of one side that has passed
   * a segment of the other side is pushed back along that segment's outward
   * normal n by the penalty force f = k delta n, k = scale m (m the node's
   * mass, scale as the striker's penalty: f (2/dt_crit)^2), and the two
   * segment nodes take -f, split by the linear weights of the closest point.
   * Both sides are checked against each other (symmetric two-pass contact,
   * Hallquist, Goudreau and Benson 1985). The stored energy is the sum of
   * k delta^2 / 2.
   *
   * The class knows nodes by a key (a global number) and holds them in an
   * order set by their reference positions, so that the forces and their
   * sums do not depend on the dof numbering or the number of MPI ranks.
   */
  class FlankContact
  {
  public:
    struct Node
    {
      std::uint64_t         key = 0;
      std::array<double, 2> X{{0., 0.}}; ///< reference position [m]
      unsigned int          notch = 0;
      unsigned int          sides = 0; ///< bit 0: first side, bit 1: second side
    };
    struct Segment
    {
      std::uint64_t a = 0, b = 0;        ///< node keys
      unsigned int  notch = 0, side = 0; ///< side 0 or 1
      /// +1 or -1: the outward normal is sign x (b - a) turned by +90 degrees
      double sign = 1.;
    };

    /// Take the flank nodes and segments of every rank (each node once).
    void
    set(std::vector<Node> nodes, const std::vector<Segment> &segments);

    bool
    empty() const
    {
      return segments.empty();
    }
    std::size_t
    n_nodes() const
    {
      return nodes.size();
    }
    const Node &
    node(const std::size_t i) const
    {
      return nodes[i];
    }
    /// The index of the node of @p key (as ordered by set()).
    std::size_t
    index_of(std::uint64_t key) const;

    /**
     * The penalty forces @p f (one per node, in the order of node()) for the
     * current positions @p x and masses @p m of the nodes, with k = @p scale
     * m; returns the stored energy. A node is checked against the segments
     * of the other side of its notch that do not contain it; only a closest
     * point inside the segment and a depth below half the shortest reference
     * segment count (a node further in is taken to lie across the body, not
     * in the other flank). Of several segments, the least deep one acts.
     */
    double
    forces(const std::vector<std::array<double, 2>> &x,
           const std::vector<double>                &m,
           double                                    scale,
           std::vector<std::array<double, 2>>       &f) const;

  private:
    struct Seg
    {
      std::size_t  a = 0, b = 0;
      unsigned int notch = 0, side = 0;
      double       sign = 1.;
    };
    std::vector<Node> nodes;
    std::vector<Seg>  segments;
    double            max_depth = 0.;
  };
} // namespace hybeam
