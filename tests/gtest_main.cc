// Google Test main for HyBeam: initialises MPI (deal.II's p4est and
// distributed vectors need it) before running the tests.
#include <hybeam/core/mpi_session.h>

#include <gtest/gtest.h>

int
main(int argc, char **argv)
{
  hybeam::MpiSession mpi(argc, argv, 1);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
