#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_tools.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/fe/mapping_q1.h>
#include <deal.II/grid/grid_tools.h>

#include <hybeam/core/binary_io.h>
#include <hybeam/core/exceptions.h>
#include <hybeam/core/parameters.h>
#include <hybeam/fem/fe_solver.h>

#include <cmath>
#include <cstdint>
#include <istream>
#include <limits>
#include <map>
#include <numeric>
#include <ostream>
#include <sstream>
#include <type_traits>

namespace hybeam
{
  using namespace dealii;

  template <int dim>
  void
  FESolver<dim>::Parameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("fem");
    {
      prm.declare_entry("degree", "2", Patterns::Integer(1, 4),
                        "Polynomial degree p of the FE_Q elements (2 is the default for "
                        "bending; Q1 locks unless many elements through the thickness).");
      prm::declare_selection(prm, "quadrature", "full", {"full", "reduced"},
                             "full: (p+1)^dim Gauss points; reduced: p^dim (faster). "
                             "Reduced Q1 in 2D is the one-point element with hourglass "
                             "control (hourglass stiffness); reduced Q2 and up have none.");
      prm::declare_real(prm, "hourglass stiffness", 1., 0., 10., "",
                        "One-point Q1 (2D, quadrature = reduced): the hourglass stiffness "
                        "as a multiple of the elastic bending stiffness of a rectangular "
                        "element (1: pure bending of a rectangle exact; 0: no control).");
      prm.declare_entry("erosion", "true", Patterns::Bool(),
                        "Delete an element when the damage at one of its quadrature "
                        "points reaches the erosion damage (and when it inverts).");
      prm.declare_entry("notch flank contact", "true", Patterns::Bool(),
                        "Penalty contact between the two flanks of each notch (2D), so "
                        "that a notch closed by the striker or by bending does not let one "
                        "flank pass through the other (docs/theory_fem.md).");
      prm::declare_real(prm, "erosion damage", 1., 0.01, 1., "",
                        "Damage at which an element is eroded.");
      prm::declare_real(prm, "linear bulk viscosity", 0.06, 0., 10., "",
                        "Linear coefficient of the bulk viscosity q = rho l (c2 l trD^2 "
                        "- c1 c trD), applied in compression.");
      prm::declare_real(prm, "quadratic bulk viscosity", 1.2, 0., 10., "",
                        "Quadratic coefficient c2 of the bulk viscosity.");
      prm.declare_entry("threads", "0", Patterns::Integer(0, 1024),
                        "Threads of the element loop (0 = the cores shared among the MPI "
                        "ranks, and one thread below 64 cells per thread). Results do not "
                        "depend on it.");
      prm.declare_entry("power iterations", "300", Patterns::Integer(0, 100000),
                        "Power iterations for the largest eigenvalue of M^-1 K at the "
                        "start: the measured stability limit 2/sqrt(lambda_max) of the FE "
                        "step (0 skips it; the element estimate min(l/c) is then taken as "
                        "the limit).");
      prm::declare_real(prm, "time step factor", 0.8, 1e-3, 1., "",
                        "The FE step is this factor times its stability limit: the "
                        "power-iteration limit at the start, lowered through the run by "
                        "the element estimate min(l/c) of the current configuration as "
                        "elements distort. Explicit codes run at 0.8 to 0.9 (LS-DYNA: "
                        "0.9); a necking perfectly plastic beam went unstable at 0.9 "
                        "(docs/theory_fem.md).");
      MeshParameters::declare_parameters(prm);
    }
    prm.leave_subsection();
  }

  template <int dim>
  void
  FESolver<dim>::Parameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("fem");
    {
      degree              = prm.get_integer("degree");
      reduced_quadrature  = prm.get("quadrature") == "reduced";
      hourglass_stiffness = prm.get_double("hourglass stiffness");
      HYBEAM_CHECK_INPUT(!(dim == 3 && degree == 1 && reduced_quadrature),
                         "fem/quadrature = reduced with fem/degree = 1 (the one-point "
                         "element with hourglass control) is available in 2D only, and "
                         "dimension = 3; allowed in 3D: quadrature = full, or degree >= 2.");
      erosion             = prm.get_bool("erosion");
      flank_contact       = prm.get_bool("notch flank contact");
      erosion_damage      = prm.get_double("erosion damage");
      linear_viscosity    = prm.get_double("linear bulk viscosity");
      quadratic_viscosity = prm.get_double("quadratic bulk viscosity");
      power_iterations    = prm.get_integer("power iterations");
      time_step_factor    = prm.get_double("time step factor");
      threads             = prm.get_integer("threads");
      mesh.parse_parameters(prm);
    }
    prm.leave_subsection();
  }

  template <int dim>
  FESolver<dim>::FESolver(MPI_Comm          comm,
                          const Parameters &parameters,
                          const Geometry   &geometry,
                          const Material   &material,
                          const Material   &jaw_material)
    : comm(comm)
    , params(parameters)
    , geometry(geometry)
    , material(material)
    , jaw_material(jaw_material)
    , triangulation(comm)
    , dof_handler(triangulation)
  {}

  template <int dim>
  void
  FESolver<dim>::setup(const double              impact_x,
                       const double              impact_half_width,
                       const std::vector<Box2D> &holes)
  {
    build_mesh(triangulation, geometry, params.mesh, impact_x, impact_half_width, holes);
    fe = std::make_unique<FESystem<dim>>(FE_Q<dim>(QGaussLobatto<1>(params.degree + 1)), dim);
    dof_handler.distribute_dofs(*fe);
    dofs_per_cell = fe->n_dofs_per_cell();

    const IndexSet owned = dof_handler.locally_owned_dofs();
    IndexSet       relevant;
    DoFTools::extract_locally_relevant_dofs(dof_handler, relevant);
    for (Vector *vec : {&u, &v, &a, &f_int, &f_ext, &mass, &inv_mass})
      vec->reinit(owned, relevant, comm);

    setup_cell_data();
    compute_mass();
    setup_boundary_dofs();
    setup_flank_contact();
  }

  namespace
  {
    // The mapping of the reference geometry: straight-sided cells, or for
    // a rod, whose hull carries a cylindrical manifold (fem/mesh.cc), cells
    // of the element's degree that follow it (isoparametric), so the nodes
    // and the volume are those of the round rod.
    template <int dim>
    std::unique_ptr<Mapping<dim>>
    reference_mapping(const Geometry &g, const unsigned int degree)
    {
      if (g.kind == Geometry::Kind::rod && degree > 1)
        return std::make_unique<MappingQ<dim>>(degree);
      return std::make_unique<MappingQ1<dim>>();
    }
  } // namespace

  template <int dim>
  void
  FESolver<dim>::setup_cell_data()
  {
    const unsigned int p = params.degree;
    const QGauss<dim>  quadrature(params.reduced_quadrature ? p : p + 1);
    n_q                                            = quadrature.size();
    const auto                             mapping = reference_mapping<dim>(geometry, p);
    FEValues<dim>                          fev(*mapping, *fe, quadrature,
                                               update_gradients | update_JxW_values | update_quadrature_points);
    std::vector<NonlocalAverage::Position> qp_X;
    const Quadrature<dim>                  support(fe->base_element(0).get_unit_support_points());
    FEValues<dim> fev_nodes(*mapping, *fe, support, update_quadrature_points);

    const unsigned int n_nodes = dofs_per_cell / dim;
    const auto        &part    = *u.get_partitioner();
    node_X.assign(n_local_dofs(), Point<dim>());
    component_of_local.assign(n_local_dofs(), 0);
    node_dofs.assign(n_local_dofs(), std::array<unsigned int, dim>());

    // grad_N: [cell][node][d][q], q padded to a multiple of 4 (zeros) so
    // that the element loop runs over quadrature points in SIMD lanes.
    // (one point: no padding, the cell is not worth four lanes)
    q_stride = n_q == 1 ? 1 : (n_q + 3) / 4 * 4;
    cell_dofs.clear();
    grad_N.clear();
    JxW.clear();
    cells.clear();
    cell_is_jaw.clear();
    cell_length0.clear();
    std::vector<types::global_dof_index> dofs(dofs_per_cell);
    const double                         t          = thickness_factor();
    double                               min_length = std::numeric_limits<double>::max();
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        if (!cell->is_locally_owned())
          continue;
        fev.reinit(cell);
        fev_nodes.reinit(cell);
        cell->get_dof_indices(dofs);
        const std::size_t base = cell_dofs.size();
        cell_dofs.resize(base + dofs_per_cell);
        for (unsigned int i = 0; i < dofs_per_cell; ++i)
          {
            const auto ci                           = fe->system_to_component_index(i);
            const auto node                         = ci.second;
            const auto loc                          = part.global_to_local(dofs[i]);
            cell_dofs[base + node * dim + ci.first] = loc;
            node_X[loc]                             = fev_nodes.quadrature_point(node);
            component_of_local[loc]                 = ci.first;
          }
        for (unsigned int node = 0; node < dofs_per_cell / dim; ++node)
          for (unsigned int d = 0; d < dim; ++d)
            node_dofs[cell_dofs[base + node * dim]][d] = cell_dofs[base + node * dim + d];
        for (unsigned int q = 0; q < n_q; ++q)
          {
            JxW.push_back(fev.JxW(q) * t);
            NonlocalAverage::Position xq{{0., 0., 0.}};
            for (unsigned int d = 0; d < dim; ++d)
              xq[d] = fev.quadrature_point(q)[d];
            qp_X.push_back(xq);
          }
        const std::size_t gbase = grad_N.size();
        grad_N.resize(gbase + n_nodes * dim * q_stride, 0.);
        for (unsigned int node = 0; node < n_nodes; ++node)
          {
            // the scalar shape function of this node: take component 0
            const unsigned int i = fe->component_to_system_index(0, node);
            for (unsigned int q = 0; q < n_q; ++q)
              {
                const auto g = fev.shape_grad_component(i, q, 0);
                for (unsigned int d = 0; d < dim; ++d)
                  grad_N[gbase + (node * dim + d) * q_stride + q] = g[d];
              }
          }
        CellData   cd;
        const bool jaw = cell->material_id() == material_id::jaw;
        cd.states.assign(n_q, (jaw ? jaw_material : material).initial_state());
        cells.push_back(std::move(cd));
        cell_is_jaw.push_back(jaw);
        cell_length0.push_back(cell->minimum_vertex_distance());
        min_length = std::min(min_length, cell->minimum_vertex_distance());
      }
    const double c = std::max(material.wave_speed(), jaw_material.wave_speed());
    dt_critical    = Utilities::MPI::min(min_length / (params.degree * c), comm);

    // Element-loop threads: fem/threads, or (0) the cores shared among the
    // ranks of this machine, one thread when there are fewer than 64 cells
    // per thread (the start and join of a parallel loop would cost more).
    {
      constexpr std::size_t min_cells_per_thread = 64;
      unsigned int          nt                   = params.threads;
      if (nt == 0)
        {
          const unsigned int ranks = Utilities::MPI::n_mpi_processes(comm);
          nt = std::max(1u, std::thread::hardware_concurrency() / std::max(1u, ranks));
          nt = static_cast<unsigned int>(
            std::max<std::size_t>(1,
                                  std::min<std::size_t>(nt, cells.size() / min_cells_per_thread)));
        }
      if (team.n_threads() != nt)
        team = ThreadTeam(nt);
    }
    cell_force.assign(cells.size() * dofs_per_cell, 0.);
    cell_result.assign(cells.size(), CellResult());
    cell_fault_text.assign(cells.size(), std::string());
    {
      const auto l2h = FETools::lexicographic_to_hierarchic_numbering<dim>(params.degree);
      lex_to_node.assign(l2h.begin(), l2h.end());
    }
    setup_hourglass();
    setup_nonlocal(qp_X);
  }

  template <int dim>
  void
  FESolver<dim>::setup_hourglass()
  {
    one_point_hourglass = params.degree == 1 && params.reduced_quadrature;
    hourglass_geometry.clear();
    hourglass.clear();
    if (!one_point_hourglass)
      return;
    Assert(dim == 2, ExcInternalError()); // refused in Parameters::parse_parameters
    if constexpr (dim == 2)
      {
        // Q1 nodes in lexicographic order (0,0), (1,0), (0,1), (1,1) of the
        // unit cell: xi_a, eta_a = -1 or +1, h_a = xi_a eta_a.
        constexpr double xi[4] = {-1., 1., -1., 1.}, eta[4] = {-1., -1., 1., 1.};
        hourglass_geometry.resize(cells.size());
        hourglass.assign(cells.size(), HourglassState());
        for (std::size_t c = 0; c < cells.size(); ++c)
          {
            HourglassGeometry &hg = hourglass_geometry[c];
            Tensor<1, 2>       X[4];
            for (unsigned int n = 0; n < 4; ++n)
              {
                const unsigned int k = lex_to_node[n];
                for (unsigned int d = 0; d < 2; ++d)
                  X[n][d] = node_X[cell_dofs[c * 8 + k * 2 + d]][d];
              }
            // Half-length vectors along xi and eta at the centre.
            Tensor<1, 2> Xxi, Xeta, hX;
            for (unsigned int n = 0; n < 4; ++n)
              {
                Xxi += 0.25 * xi[n] * X[n];
                Xeta += 0.25 * eta[n] * X[n];
                hX += xi[n] * eta[n] * X[n];
              }
            const double a = Xxi.norm(), b = Xeta.norm();
            hg.e1[0] = Xxi[0] / a;
            hg.e1[1] = Xxi[1] / a;
            // gamma_a = (h_a - (sum_b h_b X_b) . Grad N_a(centre)) / 4, by
            // FE node index (the layout of cell_dofs and grad_N).
            for (unsigned int n = 0; n < 4; ++n)
              {
                const unsigned int k  = lex_to_node[n];
                const double      *gN = &grad_N[(c * 8 + k * 2) * q_stride];
                hg.gamma[k] = 0.25 * (xi[n] * eta[n] - (hX[0] * gN[0] + hX[1] * gN[q_stride]));
              }
            const double    volume = JxW[c]; // one point: the area times the thickness factor
            const Material &mat    = cell_is_jaw[c] ? jaw_material : material;
            const double    G = mat.shear_modulus(), K = mat.bulk_modulus();
            const double E = 9. * K * G / (3. * K + G), nu = (3. * K - 2. * G) / (6. * K + 2. * G);
            // Bending in plane stress is resisted by E; in plane strain by
            // E / (1 - nu^2).
            const double modulus =
              params.hourglass_stiffness *
              (mat.stress_state() == StressState::plane_stress ? E : E / (1. - nu * nu));
            hg.rate[0]  = modulus / a;
            hg.rate[1]  = modulus / b;
            hg.force[0] = volume / (3. * a);
            hg.force[1] = volume / (3. * b);
          }
      }
  }

  template <int dim>
  double
  FESolver<dim>::hourglass_energy() const
  {
    return Utilities::MPI::sum(hourglass_energy_local, comm);
  }

  template <int dim>
  void
  FESolver<dim>::compute_mass()
  {
    // Nodal (Gauss-Lobatto) quadrature: the consistent mass matrix is
    // diagonal on these points, M_ii = rho w_i J.
    const QGaussLobatto<dim> nodal(params.degree + 1);
    const auto               mapping = reference_mapping<dim>(geometry, params.degree);
    FEValues<dim>            fev(*mapping, *fe, nodal, update_values | update_JxW_values);
    std::vector<types::global_dof_index> dofs(dofs_per_cell);
    mass           = 0.;
    const double t = thickness_factor();
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        if (!cell->is_locally_owned())
          continue;
        fev.reinit(cell);
        cell->get_dof_indices(dofs);
        const double rho =
          (cell->material_id() == material_id::jaw ? jaw_material : material).density();
        for (unsigned int i = 0; i < dofs_per_cell; ++i)
          {
            const unsigned int c = fe->system_to_component_index(i).first;
            double             m = 0.;
            for (unsigned int q = 0; q < nodal.size(); ++q)
              m += rho * fev.shape_value_component(i, q, c) * fev.JxW(q) * t;
            mass(dofs[i]) += m;
          }
      }
    mass.compress(VectorOperation::add);
    mass.update_ghost_values();
    for (unsigned int i = 0; i < mass.locally_owned_size(); ++i)
      {
        AssertThrow(mass.local_element(i) > 0, ExcMessage("non-positive lumped mass"));
        inv_mass.local_element(i) = 1. / mass.local_element(i);
      }
  }

  template <int dim>
  std::vector<std::pair<Point<dim>, double>>
  FESolver<dim>::cell_plastic_work() const
  {
    std::vector<std::pair<Point<dim>, double>> out;
    const unsigned int                         n_nodes = dofs_per_cell / dim;
    for (std::size_t c = 0; c < cells.size(); ++c)
      {
        if (cells[c].eroded)
          continue;
        double w = 0.;
        for (unsigned int q = 0; q < n_q; ++q)
          w += cells[c].states[q].w_p * JxW[c * n_q + q];
        Point<dim> centre;
        for (unsigned int n = 0; n < n_nodes; ++n)
          for (unsigned int d = 0; d < dim; ++d)
            centre[d] += node_X[cell_dofs[c * dofs_per_cell + n * dim + d]][d] / n_nodes;
        out.emplace_back(centre, w);
      }
    return out;
  }

  template <int dim>
  double
  FESolver<dim>::add_boundary_layer_mass(const unsigned int boundary, const double depth)
  {
    const QGaussLobatto<dim - 1>         nodal(params.degree + 1);
    FEFaceValues<dim>                    fev(*fe, nodal, update_values | update_JxW_values);
    std::vector<types::global_dof_index> dofs(dofs_per_cell);
    const double                         t     = thickness_factor();
    double                               added = 0.;
    Vector                               extra(mass);
    extra = 0.;
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        if (!cell->is_locally_owned())
          continue;
        const double rho =
          (cell->material_id() == material_id::jaw ? jaw_material : material).density();
        for (const unsigned int f : cell->face_indices())
          {
            if (!cell->at_boundary(f) || cell->face(f)->boundary_id() != boundary)
              continue;
            fev.reinit(cell, f);
            cell->get_dof_indices(dofs);
            for (unsigned int i = 0; i < dofs_per_cell; ++i)
              {
                const unsigned int c = fe->system_to_component_index(i).first;
                double             m = 0.;
                for (unsigned int q = 0; q < nodal.size(); ++q)
                  m += rho * depth * fev.shape_value_component(i, q, c) * fev.JxW(q) * t;
                extra(dofs[i]) += m;
                added += m;
              }
          }
      }
    extra.compress(VectorOperation::add);
    mass += extra;
    mass.update_ghost_values();
    for (unsigned int i = 0; i < mass.locally_owned_size(); ++i)
      inv_mass.local_element(i) = 1. / mass.local_element(i);
    return Utilities::MPI::sum(added, comm) / dim;
  }

  template <int dim>
  void
  FESolver<dim>::setup_boundary_dofs()
  {
    const auto                &part = *u.get_partitioner();
    std::vector<unsigned char> is_fixed(n_local_dofs(), 0), is_presc(n_local_dofs(), 0),
      is_contact(n_local_dofs(), 0);
    std::vector<types::global_dof_index> face_dofs(fe->n_dofs_per_face());
    fixed_dofs.clear();
    fixed_side.clear();
    prescribed_dofs.clear();
    prescribed_component.clear();
    contact_nodes.clear();
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        if (!cell->is_locally_owned())
          continue;
        for (const auto f : cell->face_indices())
          {
            if (!cell->face(f)->at_boundary())
              continue;
            const auto id = cell->face(f)->boundary_id();
            cell->face(f)->get_dof_indices(face_dofs);
            for (unsigned int i = 0; i < face_dofs.size(); ++i)
              {
                const auto g = face_dofs[i];
                if (!part.in_local_range(g))
                  continue;
                const auto         loc  = part.global_to_local(g);
                const unsigned int comp = fe->face_system_to_component_index(i).first;
                if ((id == boundary_id::clamp_left || id == boundary_id::clamp_right) &&
                    !is_fixed[loc])
                  {
                    is_fixed[loc] = 1;
                    fixed_dofs.push_back(loc);
                    fixed_side.push_back(id == boundary_id::clamp_left ? 0 : 1);
                  }
                if (id == boundary_id::velocity && !is_presc[loc])
                  {
                    is_presc[loc] = 1;
                    prescribed_dofs.push_back(loc);
                    prescribed_component.push_back(comp);
                  }
                if ((id == boundary_id::free_surface || id == boundary_id::velocity) && comp == 0 &&
                    !is_contact[loc])
                  {
                    is_contact[loc] = 1;
                    contact_nodes.push_back(loc);
                  }
              }
          }
      }
    // Fixed wins over prescribed; keep a node either fixed or prescribed.
    std::vector<unsigned int> presc2, comp2;
    for (unsigned int k = 0; k < prescribed_dofs.size(); ++k)
      if (!is_fixed[prescribed_dofs[k]])
        {
          presc2.push_back(prescribed_dofs[k]);
          comp2.push_back(prescribed_component[k]);
        }
    prescribed_dofs.swap(presc2);
    prescribed_component.swap(comp2);
    has_prescribed = Utilities::MPI::max(prescribed_dofs.empty() ? 0u : 1u, comm) > 0;
  }

  template <int dim>
  void
  FESolver<dim>::kick(const double half_dt, const double time)
  {
    current_time             = time;
    const unsigned int n_own = v.locally_owned_size();
    for (unsigned int i = 0; i < n_own; ++i)
      v.local_element(i) += half_dt * a.local_element(i);
    for (const auto i : fixed_dofs)
      v.local_element(i) = 0.;
    if (!prescribed_dofs.empty())
      {
        const auto &vp = geometry.velocity_patch;
        double      s  = vp.rise_time > 0 ? std::min(1., time / vp.rise_time) : 1.;
        if (time > vp.duration)
          s = 0.;
        for (unsigned int k = 0; k < prescribed_dofs.size(); ++k)
          v.local_element(prescribed_dofs[k]) = s * vp.velocity[prescribed_component[k]];
      }
    v.update_ghost_values();
  }

  template <int dim>
  void
  FESolver<dim>::drift(const double dt)
  {
    const unsigned int n_own = u.locally_owned_size();
    for (unsigned int i = 0; i < n_own; ++i)
      u.local_element(i) += dt * v.local_element(i);
    u.update_ghost_values();
  }

  template <int dim>
  void
  FESolver<dim>::add_nodal_force(const types::global_dof_index dof, const double value)
  {
    f_ext(dof) += value;
  }

  template <int dim>
  void
  FESolver<dim>::compute_forces(const double dt, Striker *striker)
  {
    internal_forces(dt, true, u, v, f_int, false);
    average_damage();

    // Contact with the striker: penalty on the surface nodes.
    if (striker != nullptr)
      {
        for (const auto loc : contact_nodes)
          {
            const auto  &nd = node_dofs[loc];
            Tensor<1, 3> x;
            for (unsigned int d = 0; d < dim; ++d)
              x[d] = node_X[loc][d] + u.local_element(nd[d]);
            const auto f = striker->contact_force(x, mass.local_element(loc));
            for (unsigned int d = 0; d < dim; ++d)
              f_ext.local_element(nd[d]) += f[d];
          }
      }
    flank_contact_forces();
    f_ext.compress(VectorOperation::add);

    // Reactions on fixed dofs, external power of prescribed ones.
    reactions = {};
    for (unsigned int k = 0; k < fixed_dofs.size(); ++k)
      {
        const unsigned int i = fixed_dofs[k];
        reactions[fixed_side[k]][component_of_local[i]] +=
          f_int.local_element(i) - f_ext.local_element(i);
      }

    // Work of the prescribed velocities: the force the body exerts on the
    // driven nodes, R = f_int - f_ext, times their displacement (trapezoidal
    // in time); the kinetic energy of the driven nodes is added in energies().
    // (The sum is collective: every rank takes part, with or without driven
    // nodes of its own; a rank-local condition here hung a 2-rank run.)
    if (has_prescribed)
      {
        prescribed_reaction.resize(prescribed_dofs.size(), 0.);
        double work = 0.;
        for (unsigned int k = 0; k < prescribed_dofs.size(); ++k)
          {
            const unsigned int i = prescribed_dofs[k];
            const double       R = f_int.local_element(i) - f_ext.local_element(i);
            work += 0.5 * (prescribed_reaction[k] + R) * v.local_element(i) * dt;
            prescribed_reaction[k] = R;
          }
        external_work += Utilities::MPI::sum(work, comm);
      }

    const unsigned int n_own = a.locally_owned_size();
    for (unsigned int i = 0; i < n_own; ++i)
      a.local_element(i) =
        (f_ext.local_element(i) - f_int.local_element(i)) * inv_mass.local_element(i);
    for (const auto i : fixed_dofs)
      a.local_element(i) = 0.;
    f_ext = 0.;
  }
} // namespace hybeam

namespace hybeam
{
  using namespace dealii;

  template <int dim>
  double
  FESolver<dim>::power_iteration_time_step() const
  {
    if (params.power_iterations == 0)
      return std::numeric_limits<double>::infinity();
    // Power iteration on M^-1 K with the linear elastic stiffness of the
    // reference configuration; the Rayleigh quotient x.Kx / x.Mx converges
    // to lambda_max from below. The start vector is a function of the
    // node position and the component, not of the dof numbers, which depend
    // on the partition: the same iterates on any number of ranks.
    auto   self = const_cast<FESolver<dim> *>(this);
    Vector x(u), y(u), zero(u);
    zero = 0.;
    for (unsigned int i = 0; i < x.locally_owned_size(); ++i)
      {
        const Point<dim> &X = node_X[i];
        double            s = 1.0 + 0.7 * component_of_local[i];
        for (unsigned int d = 0; d < dim; ++d)
          s += (1.9e3 + 0.37e3 * d) * X[d];
        x.local_element(i) = std::sin(s) + 0.1 * std::cos(3.1 * s);
      }
    for (const auto i : fixed_dofs)
      x.local_element(i) = 0.;
    double lambda = 0.;
    for (unsigned int it = 0; it < params.power_iterations; ++it)
      {
        x.update_ghost_values();
        self->internal_forces(0., false, x, zero, y, true);
        double xKx = 0., xMx = 0.;
        for (unsigned int i = 0; i < x.locally_owned_size(); ++i)
          {
            xKx += x.local_element(i) * y.local_element(i);
            xMx += x.local_element(i) * x.local_element(i) * mass.local_element(i);
          }
        lambda = Utilities::MPI::sum(xKx, comm) / Utilities::MPI::sum(xMx, comm);
        for (unsigned int i = 0; i < x.locally_owned_size(); ++i)
          x.local_element(i) = y.local_element(i) * inv_mass.local_element(i);
        for (const auto i : fixed_dofs)
          x.local_element(i) = 0.;
        const double norm = x.l2_norm();
        if (!(norm > 0.))
          break;
        x /= norm;
      }
    return 2. / std::sqrt(lambda);
  }

  template <int dim>
  EnergyReport
  FESolver<dim>::energies() const
  {
    double ke = 0.;
    for (unsigned int i = 0; i < v.locally_owned_size(); ++i)
      ke += 0.5 * mass.local_element(i) * v.local_element(i) * v.local_element(i);
    double ke_driven = 0.;
    for (const auto i : prescribed_dofs)
      ke_driven += 0.5 * mass.local_element(i) * v.local_element(i) * v.local_element(i);
    const double local[4] = {ke, internal_energy_local, plastic_energy_local, ke_driven};
    double       global[4];
    Utilities::MPI::sum(ArrayView<const double>(local, 4), comm, ArrayView<double>(global, 4));
    EnergyReport e;
    e.kinetic  = global[0];
    e.internal = global[1];
    e.plastic  = global[2];
    // (with the work of the hourglass forces of one-point Q1)
    e.viscous       = Utilities::MPI::sum(viscous_work + hourglass_energy_local, comm);
    e.eroded        = Utilities::MPI::sum(eroded_energy, comm);
    e.external      = external_work + global[3];
    e.plastic_total = e.plastic + Utilities::MPI::sum(eroded_plastic, comm);
    return e;
  }

  template <int dim>
  std::array<Tensor<1, 3>, 2>
  FESolver<dim>::clamp_reactions() const
  {
    std::array<Tensor<1, 3>, 2> r;
    for (unsigned int s = 0; s < 2; ++s)
      for (unsigned int d = 0; d < 3; ++d)
        r[s][d] = Utilities::MPI::sum(reactions[s][d], comm);
    return r;
  }

  template <int dim>
  typename FESolver<dim>::ProbeValue
  FESolver<dim>::probe(const Point<3> &reference_point)
  {
    ProbeData *pd = nullptr;
    for (auto &p : probes)
      if (p.point.distance(reference_point) == 0.)
        pd = &p;
    if (pd == nullptr)
      {
        probes.emplace_back();
        pd        = &probes.back();
        pd->point = reference_point;
        Point<dim> X;
        for (unsigned int d = 0; d < dim; ++d)
          X[d] = reference_point[d];
        const MappingQ1<dim> mapping;
        try
          {
            const auto found = GridTools::find_active_cell_around_point(mapping, dof_handler, X);
            if (found.first.state() == IteratorState::valid && found.first->is_locally_owned())
              {
                pd->owned = true;
                const Quadrature<dim> q(GeometryInfo<dim>::project_to_unit_cell(found.second));
                FEValues<dim>         fev(mapping, *fe, q, update_values);
                fev.reinit(found.first);
                std::vector<types::global_dof_index> dofs(dofs_per_cell);
                found.first->get_dof_indices(dofs);
                for (unsigned int i = 0; i < dofs_per_cell; ++i)
                  {
                    const unsigned int c = fe->system_to_component_index(i).first;
                    pd->dofs.push_back(u.get_partitioner()->global_to_local(dofs[i]));
                    pd->N.push_back(fev.shape_value_component(i, 0, c));
                    pd->component.push_back(c);
                  }
                // index of the cell among the locally owned ones
                std::size_t k = 0;
                for (const auto &cell : dof_handler.active_cell_iterators())
                  if (cell->is_locally_owned())
                    {
                      if (cell == found.first)
                        break;
                      ++k;
                    }
                pd->cell = k;
              }
          }
        catch (...)
          {
            // the point is not in this rank's part of the mesh
          }
        // Exactly one rank evaluates the probe: the lowest that owns it.
        const unsigned int me = Utilities::MPI::this_mpi_process(comm);
        const unsigned int owner =
          Utilities::MPI::min(pd->owned ? me : std::numeric_limits<unsigned int>::max(), comm);
        pd->found = owner != std::numeric_limits<unsigned int>::max();
        if (me != owner)
          {
            pd->owned = false;
            pd->dofs.clear();
          }
      }
    double vals[15] = {};
    for (unsigned int k = 0; k < pd->dofs.size(); ++k)
      {
        vals[pd->component[k]] += pd->N[k] * u.local_element(pd->dofs[k]);
        vals[3 + pd->component[k]] += pd->N[k] * v.local_element(pd->dofs[k]);
      }
    if (pd->owned)
      {
        const auto &states = cells[pd->cell].states;
        for (const auto &st : states)
          {
            const auto s = st.stress();
            for (unsigned int i = 0; i < 3; ++i)
              for (unsigned int j = 0; j < 3; ++j)
                if (j >= i)
                  vals[6 + (i == j ? i : (i + j + 2))] += s[i][j] / states.size();
          }
      }
    double global[15];
    Utilities::MPI::sum(ArrayView<const double>(vals, 15), comm, ArrayView<double>(global, 15));
    ProbeValue r;
    r.found = pd->found;
    for (unsigned int d = 0; d < 3; ++d)
      {
        r.u[d] = global[d];
        r.v[d] = global[3 + d];
      }
    // symmetric storage: xx yy zz, then xy (3), xz (4), yz (5)
    r.stress[0][0] = global[6];
    r.stress[1][1] = global[7];
    r.stress[2][2] = global[8];
    r.stress[0][1] = r.stress[1][0] = global[6 + 3];
    r.stress[0][2] = r.stress[2][0] = global[6 + 4];
    r.stress[1][2] = r.stress[2][1] = global[6 + 5];
    return r;
  }

  template <int dim>
  void
  FESolver<dim>::set_initial_velocity(const std::function<Tensor<1, 3>(const Point<3> &)> &velocity)
  {
    for (unsigned int i = 0; i < v.locally_owned_size(); ++i)
      {
        Point<3> X;
        for (unsigned int d = 0; d < dim; ++d)
          X[d] = node_X[i][d];
        v.local_element(i) = velocity(X)[component_of_local[i]];
      }
    for (const auto i : fixed_dofs)
      v.local_element(i) = 0.;
    v.update_ghost_values();
  }

  template <int dim>
  std::pair<double, double>
  FESolver<dim>::max_damage_and_plastic_strain() const
  {
    double dmax = 0., emax = 0.;
    for (std::size_t c = 0; c < cells.size(); ++c)
      for (unsigned int q = 0; q < n_q; ++q)
        {
          dmax = std::max(dmax, point_damage(c, q));
          emax = std::max(emax, cells[c].states[q].eps_p);
        }
    return {Utilities::MPI::max(dmax, comm), Utilities::MPI::max(emax, comm)};
  }

  template <int dim>
  unsigned int
  FESolver<dim>::n_eroded_cells() const
  {
    return Utilities::MPI::sum(n_eroded, comm);
  }

  template <int dim>
  unsigned int
  FESolver<dim>::n_cells_eroded_by_damage() const
  {
    return Utilities::MPI::sum(n_eroded_by_damage, comm);
  }

  template <int dim>
  std::vector<Point<dim>>
  FESolver<dim>::eroded_cell_centres() const
  {
    const auto              all = Utilities::MPI::all_gather(comm, eroded_centres);
    std::vector<Point<dim>> out;
    for (const auto &part : all)
      out.insert(out.end(), part.begin(), part.end());
    return out;
  }

  template <int dim>
  double
  FESolver<dim>::first_erosion_time() const
  {
    return Utilities::MPI::min(first_erosion, comm);
  }

  template <int dim>
  std::string
  FESolver<dim>::non_finite_location() const
  {
    const auto node_text = [&](const unsigned int i) {
      std::ostringstream t;
      t << "(";
      for (unsigned int d = 0; d < dim; ++d)
        t << (d ? ", " : "") << node_X[i][d];
      t << ")";
      return t.str();
    };
    for (const auto &[name, vec] : {std::pair<const char *, const Vector *>{"displacement", &u},
                                    {"velocity", &v},
                                    {"acceleration", &a}})
      for (unsigned int i = 0; i < vec->locally_owned_size(); ++i)
        if (!std::isfinite(vec->local_element(i)))
          return internal::concat("FE ", name, " ", vec->local_element(i),
                                  " at the node with reference position ", node_text(i));
    for (std::size_t c = 0; c < cells.size(); ++c)
      if (!cells[c].eroded)
        for (unsigned int q = 0; q < cells[c].states.size(); ++q)
          {
            const auto &st = cells[c].states[q];
            bool        ok = std::isfinite(st.p);
            for (unsigned int k = 0; k < 3; ++k)
              for (unsigned int l = k; l < 3; ++l)
                ok = ok && std::isfinite(st.S[k][l]);
            if (!ok)
              return internal::concat("FE stress at quadrature point ", q,
                                      " of the cell with a node at ",
                                      node_text(cell_dof_indices(c)[0]));
          }
    return "";
  }

  template <int dim>
  double
  FESolver<dim>::total_mass() const
  {
    double m = 0.;
    for (unsigned int i = 0; i < mass.locally_owned_size(); ++i)
      m += mass.local_element(i);
    return Utilities::MPI::sum(m, comm) / dim;
  }

  template <int dim>
  unsigned int
  FESolver<dim>::retire_fragments(const Point<dim> &lo, const Point<dim> &hi)
  {
    const std::vector<long long> piece_of = fragment_cells(&lo, &hi);
    std::vector<double>          internal_here;
    const std::vector<Fragment>  found = fragment_books(piece_of, internal_here);
    for (std::size_t c = 0; c < cells.size(); ++c)
      {
        if (piece_of[c] < 0)
          continue;
        for (unsigned int q = 0; q < n_q; ++q)
          eroded_plastic += cells[c].states[q].w_p * JxW[c * n_q + q];
        if (one_point_hourglass)
          viscous_work += hourglass[c].work; // stays in the numerical work
        cells[c].eroded = true;
        ++n_retired_cells;
      }
    for (const double e : internal_here)
      eroded_energy += e; // this rank's part of the fragments' internal energy
    fragments.insert(fragments.end(), found.begin(), found.end());
    return static_cast<unsigned int>(found.size());
  }

  template <int dim>
  std::vector<Fragment>
  FESolver<dim>::detached_pieces() const
  {
    std::vector<double> internal_here;
    return fragment_books(fragment_cells(nullptr, nullptr), internal_here);
  }

  template <int dim>
  std::vector<long long>
  FESolver<dim>::fragment_cells(const Point<dim> *lo, const Point<dim> *hi) const
  {
    // Pieces of this rank: union of the intact cells that share a node.
    const std::size_t        nc = cells.size();
    std::vector<std::size_t> parent(nc);
    std::iota(parent.begin(), parent.end(), 0);
    const auto find = [&](std::size_t a) {
      while (parent[a] != a)
        a = parent[a] = parent[parent[a]];
      return a;
    };
    const unsigned int     n_own = u.locally_owned_size();
    std::vector<long long> cell_of_node(n_local_dofs(), -1);
    for (std::size_t c = 0; c < nc; ++c)
      if (!cells[c].eroded)
        for (unsigned int k = 0; k < dofs_per_cell; k += dim)
          {
            long long &o = cell_of_node[cell_dofs[c * dofs_per_cell + k]];
            if (o < 0)
              o = static_cast<long long>(c);
            else
              parent[find(c)] = find(std::size_t(o));
          }
    // The x dof of the node of every local dof.
    std::vector<unsigned int> x_dof(cell_of_node.size(), 0);
    for (std::size_t c = 0; c < nc; ++c)
      for (unsigned int k = 0; k < dofs_per_cell; ++k)
        x_dof[cell_dofs[c * dofs_per_cell + k]] = cell_dofs[c * dofs_per_cell + k / dim * dim];
    std::vector<unsigned char> anchored(nc, 0), outside(nc, lo == nullptr ? 1 : 0);
    for (const unsigned int i : fixed_dofs)
      if (cell_of_node[x_dof[i]] >= 0)
        anchored[find(std::size_t(cell_of_node[x_dof[i]]))] = 1;
    for (unsigned int i = 0; i < n_own && lo != nullptr; ++i)
      {
        const unsigned int c = component_of_local[i];
        const double       x = node_X[i][c] + u.local_element(i);
        const long long    o = cell_of_node[x_dof[i]];
        if ((x < (*lo)[c] || x > (*hi)[c]) && o >= 0)
          outside[find(std::size_t(o))] = 1;
      }
    return pieces_across_ranks(cell_of_node, find, anchored, outside);
  }

  // Each fragment's sums over this rank's cells and owned nodes, then over
  // the ranks: mass, momentum, kinetic and internal energy, cells.
  template <int dim>
  std::vector<Fragment>
  FESolver<dim>::fragment_books(const std::vector<long long> &piece_of,
                                std::vector<double>          &internal_here) const
  {
    unsigned int n = 0;
    for (const long long p : piece_of)
      n = std::max<unsigned int>(n, static_cast<unsigned int>(p + 1));
    n                             = Utilities::MPI::max(n, comm);
    constexpr unsigned int n_sums = 7;
    std::vector<double>    sums(n_sums * n, 0.), total(n_sums * n, 0.);
    // The fragment of each dof (+1), known to its owner also where only
    // another rank's cells of the fragment hold it.
    Vector tag(u);
    tag = 0.;
    for (std::size_t c = 0; c < cells.size(); ++c)
      {
        if (piece_of[c] < 0)
          continue;
        double *fs = &sums[n_sums * piece_of[c]];
        for (unsigned int q = 0; q < n_q; ++q)
          fs[5] += cells[c].states[q].w_int * JxW[c * n_q + q];
        for (unsigned int k = 0; k < dofs_per_cell; ++k)
          tag.local_element(cell_dofs[c * dofs_per_cell + k]) = double(piece_of[c] + 1);
        fs[6] += 1.;
      }
    tag.compress(VectorOperation::max);
    for (unsigned int i = 0; i < u.locally_owned_size(); ++i)
      if (tag.local_element(i) > 0.)
        {
          double      *fs = &sums[n_sums * (std::llround(tag.local_element(i)) - 1)];
          const double m = mass.local_element(i), vi = v.local_element(i);
          fs[1 + component_of_local[i]] += m * vi;
          fs[4] += 0.5 * m * vi * vi;
          if (component_of_local[i] == 0)
            fs[0] += m;
        }
    internal_here.assign(n, 0.);
    for (unsigned int f = 0; f < n; ++f)
      internal_here[f] = sums[n_sums * f + 5];
    if (n > 0)
      Utilities::MPI::sum(sums, comm, total);
    std::vector<Fragment> found(n);
    for (unsigned int f = 0; f < n; ++f)
      {
        const double *fs = &total[n_sums * f];
        Fragment     &fr = found[f];
        fr.time          = current_time;
        fr.mass          = fs[0];
        for (unsigned int d = 0; d < dim; ++d)
          fr.momentum[d] = fs[1 + d];
        fr.kinetic  = fs[4];
        fr.internal = fs[5];
        fr.points   = static_cast<unsigned int>(std::llround(fs[6]));
      }
    return found;
  }

  // The pieces of all ranks joined where they share a node: every rank
  // sends, per piece (root r of its cells, in increasing r), whether it
  // holds a fixed dof, whether a node is outside the box, and the global
  // numbers of its nodes that another rank may also hold (ghosts here, or
  // owned here and ghosts there). Every rank joins them the same way, so
  // the fragment numbers agree. A fragment: a joined piece with a node
  // outside and no fixed dof while some piece has one. Collective.
  template <int dim>
  template <typename Find>
  std::vector<long long>
  FESolver<dim>::pieces_across_ranks(const std::vector<long long>     &cell_of_node,
                                     Find                             &find,
                                     const std::vector<unsigned char> &anchored,
                                     const std::vector<unsigned char> &outside) const
  {
    const auto                &part  = *u.get_partitioner();
    const unsigned int         n_own = u.locally_owned_size();
    std::vector<unsigned char> shared(cell_of_node.size(), 0);
    for (std::size_t i = n_own; i < shared.size(); ++i)
      shared[i] = 1;
    for (const auto &range : part.import_indices())
      for (unsigned int i = range.first; i < range.second; ++i)
        shared[i] = 1;
    const std::size_t nc = cells.size();
    // This rank's pieces and their rows [anchored, outside, n, keys...].
    std::vector<long long>           piece_index(nc, -1);
    std::vector<std::vector<double>> keys;
    for (std::size_t c = 0; c < nc; ++c)
      if (!cells[c].eroded && find(c) == c)
        {
          piece_index[c] = static_cast<long long>(keys.size());
          keys.push_back({double(anchored[c]), double(outside[c])});
        }
    for (std::size_t i = 0; i < cell_of_node.size(); ++i)
      if (cell_of_node[i] >= 0 && shared[i] && component_of_local[i] == 0)
        keys[piece_index[find(std::size_t(cell_of_node[i]))]].push_back(
          double(part.local_to_global(i)));
    std::vector<double> rows;
    for (const auto &k : keys)
      {
        rows.push_back(double(k.size() - 2));
        rows.insert(rows.end(), k.begin(), k.end());
      }
    // Join: global piece ids in the order (rank, piece).
    const auto                    all = Utilities::MPI::all_gather(comm, rows);
    std::vector<std::size_t>      gparent;
    std::vector<unsigned char>    ganchored, goutside;
    std::vector<std::size_t>      first_of_rank;
    std::map<double, std::size_t> piece_of_key;
    const auto                    gfind = [&](std::size_t a) {
      while (gparent[a] != a)
        a = gparent[a] = gparent[gparent[a]];
      return a;
    };
    for (const auto &r : all)
      {
        first_of_rank.push_back(gparent.size());
        for (std::size_t k = 0; k < r.size();)
          {
            const std::size_t n  = static_cast<std::size_t>(r[k]);
            const std::size_t id = gparent.size();
            gparent.push_back(id);
            ganchored.push_back(r[k + 1] > 0.);
            goutside.push_back(r[k + 2] > 0.);
            for (std::size_t j = 0; j < n; ++j)
              {
                const auto [it, fresh] = piece_of_key.emplace(r[k + 3 + j], id);
                if (!fresh)
                  {
                    const std::size_t a = gfind(id), b = gfind(it->second);
                    gparent[std::max(a, b)] = std::min(a, b);
                  }
              }
            k += 3 + n;
          }
      }
    bool any_anchor = false;
    for (std::size_t id = 0; id < gparent.size(); ++id)
      {
        any_anchor           = any_anchor || ganchored[id];
        ganchored[gfind(id)] = ganchored[gfind(id)] || ganchored[id];
        goutside[gfind(id)]  = goutside[gfind(id)] || goutside[id];
      }
    // Fragment numbers in the order of their smallest piece id.
    std::vector<long long> fragment_of(gparent.size(), -1);
    long long              n_fragments = 0;
    for (std::size_t id = 0; id < gparent.size() && any_anchor; ++id)
      {
        const std::size_t root = gfind(id);
        if (goutside[root] && !ganchored[root] && fragment_of[root] < 0)
          fragment_of[root] = n_fragments++;
      }
    const std::size_t      mine = first_of_rank[Utilities::MPI::this_mpi_process(comm)];
    std::vector<long long> piece_of(nc, -1);
    for (std::size_t c = 0; c < nc; ++c)
      if (!cells[c].eroded)
        piece_of[c] = fragment_of[gfind(mine + std::size_t(piece_index[find(c)]))];
    return piece_of;
  }

  template <int dim>
  std::string
  FESolver<dim>::node_outside(const Point<dim> &lo, const Point<dim> &hi) const
  {
    // Nodes of eroded cells only (debris) fly on freely and do not count;
    // which nodes still belong to an intact cell is recounted after an
    // erosion.
    if (attached_eroded_count != n_eroded + n_retired_cells ||
        attached.size() != u.locally_owned_size())
      {
        attached.assign(u.locally_owned_size(), 0);
        for (unsigned int c = 0; c < cells.size(); ++c)
          if (!cells[c].eroded)
            for (unsigned int k = 0; k < dofs_per_cell; ++k)
              if (cell_dofs[c * dofs_per_cell + k] < attached.size())
                attached[cell_dofs[c * dofs_per_cell + k]] = 1;
        attached_eroded_count = n_eroded + n_retired_cells;
      }
    const unsigned int n_own = u.locally_owned_size();
    for (unsigned int i = 0; i < n_own; ++i)
      {
        const unsigned int c = component_of_local[i];
        const double       x = node_X[i][c] + u.local_element(i);
        if ((x < lo[c] || x > hi[c]) && attached[i])
          {
            std::ostringstream s;
            s << "FE node with reference position (" << node_X[i] << ") moved to "
              << "xyz"[c] << " = " << x << " m, outside the domain bounds [" << lo[c] << ", "
              << hi[c] << "] m";
            return s.str();
          }
      }
    return std::string();
  }

  template <int dim>
  void
  FESolver<dim>::inject_nan()
  {
    // a dof that is neither fixed nor prescribed, in the middle of the range
    std::vector<unsigned char> constrained(v.locally_owned_size(), 0);
    for (const auto i : fixed_dofs)
      constrained[i] = 1;
    for (const auto i : prescribed_dofs)
      constrained[i] = 1;
    for (unsigned int k = 0; k < constrained.size(); ++k)
      {
        const unsigned int i = (constrained.size() / 2 + k) % constrained.size();
        if (!constrained[i])
          {
            v.local_element(i) = std::numeric_limits<double>::quiet_NaN();
            break;
          }
      }
    v.update_ghost_values();
  }

  using binary::put;
  using binary::put_vector;

  static_assert(std::is_trivially_copyable<MaterialPointState>::value,
                "checkpoints copy material states as bytes");

  template <int dim>
  void
  FESolver<dim>::save(std::ostream &out) const
  {
    const std::uint64_t n_local = u.locally_owned_size(), n_cells = cells.size();
    put(out, n_local);
    put(out, n_cells);
    put(out, static_cast<std::uint64_t>(n_q));
    for (const Vector *vec : {&u, &v, &a})
      for (unsigned int i = 0; i < n_local; ++i)
        put(out, vec->local_element(i));
    for (const auto &cd : cells)
      {
        put(out, static_cast<unsigned char>(cd.eroded));
        binary::put_raw(out, cd.states.data(), cd.states.size());
      }
    for (const double x :
         {dt_critical, viscous_work, eroded_energy, external_work, eroded_plastic, current_time,
          internal_energy_local, plastic_energy_local, first_erosion, flank_energy})
      put(out, x);
    put(out, n_eroded);
    put(out, n_eroded_by_damage);
    put(out, n_retired_cells);
    put_vector(out, fragments);
    put_vector(out, eroded_centres);
    put_vector(out, prescribed_reaction);
    put(out, reactions);
    put_vector(out, hourglass);
  }

  template <int dim>
  void
  FESolver<dim>::load(std::istream &in)
  {
    binary::Reader      r(in, "fem checkpoint");
    const std::uint64_t n_local = r.value<std::uint64_t>(), n_cells = r.value<std::uint64_t>(),
                        nq = r.value<std::uint64_t>();
    HYBEAM_CHECK_INPUT(n_local == u.locally_owned_size() && n_cells == cells.size() && nq == n_q,
                       "fem checkpoint: it does not fit this mesh (another case, another number "
                       "of ranks, or another version?)");
    for (Vector *vec : {&u, &v, &a})
      for (unsigned int i = 0; i < n_local; ++i)
        r.value(vec->local_element(i));
    for (auto &cd : cells)
      {
        cd.eroded = r.value<unsigned char>() != 0;
        r.raw(cd.states.data(), cd.states.size());
      }
    for (double *x : {&dt_critical, &viscous_work, &eroded_energy, &external_work, &eroded_plastic,
                      &current_time, &internal_energy_local, &plastic_energy_local, &first_erosion,
                      &flank_energy})
      r.value(*x);
    r.value(n_eroded);
    r.value(n_eroded_by_damage);
    r.value(n_retired_cells);
    r.vector(fragments, "retired fragments", cells.size());
    r.vector(eroded_centres, "eroded cell centres", cells.size());
    r.vector(prescribed_reaction, prescribed_dofs.size(), "prescribed reactions", true);
    r.value(reactions);
    r.vector(hourglass, one_point_hourglass ? cells.size() : 0,
             "hourglass states (another fem/quadrature or fem/degree?)");
    hourglass_energy_local = 0.;
    for (std::size_t c = 0; c < hourglass.size() && c < cells.size(); ++c)
      if (!cells[c].eroded)
        hourglass_energy_local += hourglass[c].work;
    u.update_ghost_values();
    v.update_ghost_values();
    average_damage(); // a function of the states: as after the step written
  }

  // Nonlocal damage (docs/theory_material.md §6): the weights over this
  // rank's points (jaw cells take no part) and the points of other ranks
  // within the length l of this rank's box, copied once.
  template <int dim>
  void
  FESolver<dim>::setup_nonlocal(const std::vector<NonlocalAverage::Position> &qp_X)
  {
    const double l = material.nonlocal_length();
    nonlocal_on    = l > 0.;
    if (!nonlocal_on)
      return;
    const std::size_t   n_own = qp_X.size();
    std::vector<double> vol(n_own, 0.);
    for (std::size_t c = 0; c < cells.size(); ++c)
      for (unsigned int q = 0; q < n_q; ++q)
        vol[c * n_q + q] = cell_is_jaw[c] ? 0. : JxW[c * n_q + q];
    // This rank's box, and the distance of a point from a box.
    std::array<double, 6> box = {{1e300, 1e300, 1e300, -1e300, -1e300, -1e300}};
    for (const auto &x : qp_X)
      for (unsigned int d = 0; d < 3; ++d)
        {
          box[d]     = std::min(box[d], x[d]);
          box[3 + d] = std::max(box[3 + d], x[d]);
        }
    const auto near_box = [l](const NonlocalAverage::Position &x, const double *b) {
      double r2 = 0.;
      for (unsigned int d = 0; d < 3; ++d)
        {
          const double g = std::max({b[d] - x[d], 0., x[d] - b[3 + d]});
          r2 += g * g;
        }
      return r2 < l * l;
    };
    const unsigned int rank = Utilities::MPI::this_mpi_process(comm);
    const unsigned int nr   = Utilities::MPI::n_mpi_processes(comm);
    const auto         boxes =
      Utilities::MPI::all_gather(comm, std::vector<double>(box.begin(), box.end()));
    // Export: own points within l of another rank's box (position, volume).
    nonlocal_export.clear();
    std::vector<double> out;
    for (std::size_t i = 0; i < n_own; ++i)
      for (unsigned int r = 0; r < nr; ++r)
        if (r != rank && boxes[r].size() == 6 && near_box(qp_X[i], boxes[r].data()))
          {
            nonlocal_export.push_back(i);
            out.insert(out.end(), {qp_X[i][0], qp_X[i][1], qp_X[i][2], vol[i]});
            break;
          }
    std::vector<NonlocalAverage::Position> X = qp_X;
    nonlocal_import_from.clear();
    if (nr > 1)
      {
        const auto  all  = Utilities::MPI::all_gather(comm, out);
        std::size_t base = 0; // index into the concatenated export values
        for (unsigned int r = 0; r < nr; ++r)
          {
            for (std::size_t k = 0; k + 3 < all[r].size(); k += 4)
              {
                const NonlocalAverage::Position x{{all[r][k], all[r][k + 1], all[r][k + 2]}};
                if (r != rank && near_box(x, box.data()))
                  {
                    X.push_back(x);
                    vol.push_back(all[r][k + 3]);
                    nonlocal_import_from.push_back(base + k / 4);
                  }
              }
            base += all[r].size() / 4;
          }
      }
    nonlocal.build(X, vol, n_own, l,
                   [this](const NonlocalAverage::Position &a, const NonlocalAverage::Position &b) {
                     return !geometry.segment_touches_notch(a[0], a[1], b[0], b[1]);
                   });
    damage_driver.assign(X.size(), 0.);
    damage_nl.assign(n_own, 0.);
    average_damage();
  }

  // The nonlocal damage of every own point from the local drivers of the
  // step (collective with more than one rank).
  template <int dim>
  void
  FESolver<dim>::average_damage()
  {
    if (!nonlocal_on)
      return;
    const std::size_t n_own = damage_nl.size();
    for (std::size_t c = 0; c < cells.size(); ++c)
      for (unsigned int q = 0; q < n_q; ++q)
        damage_driver[c * n_q + q] = cells[c].states[q].damage;
    if (Utilities::MPI::n_mpi_processes(comm) > 1)
      {
        std::vector<double> out(nonlocal_export.size());
        for (std::size_t k = 0; k < out.size(); ++k)
          out[k] = damage_driver[nonlocal_export[k]];
        const auto          all = Utilities::MPI::all_gather(comm, out);
        std::vector<double> flat;
        for (const auto &a : all)
          flat.insert(flat.end(), a.begin(), a.end());
        for (std::size_t k = 0; k < nonlocal_import_from.size(); ++k)
          damage_driver[n_own + k] = flat[nonlocal_import_from[k]];
      }
    // Only the rows within reach of a positive driver (the others are 0).
    nonlocal.average(damage_driver.data(), damage_nl.data(), team);
  }

  template class FESolver<2>;
  template class FESolver<3>;
} // namespace hybeam
