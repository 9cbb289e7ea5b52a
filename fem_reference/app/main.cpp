// fem_reference: the FE reference solver of pbdwood.
//   fem_reference run SCENE.json --out DIR [--preconditioner gamg|boomeramg|mumps] [--quiet]
// Runs distributed under mpirun. PETSc options can be passed through PETSC_OPTIONS.
#include <deal.II/base/mpi.h>

#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

#include "fem_reference/run_output.hpp"
#include "wood/scene.hpp"

namespace {

constexpr const char* usage =
    "usage: fem_reference run SCENE.json --out DIR [--preconditioner gamg|boomeramg|mumps] "
    "[--quiet]";

struct Arguments {
  std::string scene, out, preconditioner;  ///< empty: the scene's choice
  bool quiet = false;                      ///< no line per load step
};

Arguments parse(const std::vector<std::string>& args) {
  if (args.empty() || args[0] != "run") throw std::invalid_argument(usage);
  Arguments a;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw std::invalid_argument(args[i] + " needs a value; " + usage);
      return args[++i];
    };
    if (args[i] == "--out")
      a.out = value();
    else if (args[i] == "--preconditioner")
      a.preconditioner = value();
    else if (args[i] == "--quiet")
      a.quiet = true;
    else if (!args[i].empty() && args[i][0] != '-' && a.scene.empty())
      a.scene = args[i];
    else
      throw std::invalid_argument("unknown argument '" + args[i] + "'; " + usage);
  }
  if (a.scene.empty() || a.out.empty()) throw std::invalid_argument(usage);
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace dealii;
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const MPI_Comm comm = MPI_COMM_WORLD;
  const bool root = Utilities::MPI::this_mpi_process(comm) == 0;
  try {
    const Arguments a = parse(std::vector<std::string>(argv + 1, argv + argc));
    const wood::Scene scene = wood::load_scene(a.scene);
    fem_reference::ProblemSettings settings = fem_reference::settings_from_scene(scene);
    if (!a.preconditioner.empty()) settings.linear.preconditioner = a.preconditioner;
    settings.progress = !a.quiet;
    const auto r = fem_reference::run_to_directory(scene, settings, a.out, comm);
    if (root) {
      std::cout << "fem_reference: " << scene.name << ": " << r.cells << " cells, " << r.dofs
                << " DoFs, " << r.ranks << " rank(s), " << r.load_steps << " load steps, "
                << r.newton_iterations << " Newton / " << r.linear_iterations << " CG iterations ("
                << (settings.linear.method == "matrix_free" ? "matrix-free, p-multigrid"
                                                            : settings.linear.preconditioner)
                << "), " << std::setprecision(3) << r.wall_time_s << " s\n";
      for (const auto& h : r.handles) {
        const auto& u = h.displacement_m.back();
        const auto& f = h.reaction_force_N.back();
        std::cout << "  " << h.name << ": u = [" << std::setprecision(6) << u[0] << ", " << u[1]
                  << ", " << u[2] << "] m, F = [" << f[0] << ", " << f[1] << ", " << f[2]
                  << "] N\n";
      }
      std::cout << "  written to " << a.out << '\n';
      if (r.stopped) std::cout << "  " << r.stop_message << '\n';
      if (r.fractured) std::cout << "  fractured (damage reached 0.99)\n";
    }
    // Softening to failure is a successful run; stopping without fracture is not (outputs are
    // written either way).
    return r.stopped && !r.fractured ? 3 : 0;
  } catch (const wood::SceneError& e) {
    // Raised identically on every rank (all ranks read the same file), so no abort is needed.
    if (root) std::cerr << "fem_reference: " << e.what() << '\n';
    return 1;
  } catch (const std::invalid_argument& e) {
    if (root) std::cerr << "fem_reference: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    // Possibly raised on one rank only: take the others down rather than leave them waiting.
    std::string msg = e.what();
    if (const auto nl = msg.find('\n'); nl != std::string::npos) msg = msg.substr(0, nl);
    std::cerr << "fem_reference: error: " << msg << '\n';
    if (Utilities::MPI::n_mpi_processes(comm) > 1) MPI_Abort(comm, 1);
    return 1;
  }
}
