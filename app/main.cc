// The `hybeam` command. Thin on purpose: initialise MPI, hand the arguments
// to the sub-command table (commands.cc), and turn every error into a
// message and an exit code.
#include <hybeam/core/exceptions.h>
#include <hybeam/core/mpi_session.h>
#include <hybeam/core/parameters.h>

#include <hybeam/io/history.h>

#include "commands.h"

#include <cstdlib>
#include <iostream>
#include <new>

int
main(int argc, char **argv)
{
  try
    {
      hybeam::MpiSession mpi(argc, argv);
      try
        {
          return hybeam::app::dispatch(std::vector<std::string>(argv + 1, argv + argc));
        }
      catch (const hybeam::InputError &e)
        {
          std::cerr << "hybeam: error: " << e.what() << std::endl;
          if (hybeam::hdf5_close_failed())
            {
              // A write failed (disk full?) and HDF5 could not close its file:
              // its shutdown at MPI_Finalize would crash. What was written
              // before is on disk; leave without finalising.
              std::cout.flush();
              std::_Exit(hybeam::exit_bad_input);
            }
          return hybeam::exit_bad_input;
        }
      catch (const std::bad_alloc &)
        {
          // Setup refuses a case whose estimate does not fit (coupling/case.cc);
          // this is what is left when the estimate was short.
          std::cerr << "hybeam: error: out of memory: the case needs more memory than this run "
                       "may use (hybeam check CASE prints the estimate and the limit); allowed: "
                       "a case that fits (a larger sph/particle spacing or fewer elements)."
                    << std::endl;
          return hybeam::exit_bad_input;
        }
      catch (const hybeam::NumericalFault &e)
        {
          std::cerr << "hybeam: numerical fault: " << hybeam::internal::printable(e.what())
                    << std::endl;
          return hybeam::exit_numerical_fault;
        }
      catch (const hybeam::Interrupted &e)
        {
          std::cerr << "hybeam: " << hybeam::internal::printable(e.what()) << std::endl;
          return hybeam::exit_interrupted;
        }
    }
  catch (const std::exception &e)
    {
      std::cerr << "hybeam: internal error: "
                << hybeam::internal::printable(hybeam::prm::exception_text(e)) << std::endl;
      return hybeam::exit_internal_error;
    }
  catch (...)
    {
      std::cerr << "hybeam: internal error of unknown type" << std::endl;
      return hybeam::exit_internal_error;
    }
}
