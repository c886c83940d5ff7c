#pragma once

#include <istream>
#include <ostream>

namespace hybeam
{
  /// Raw binary write/read of a trivially copyable value (checkpoints).
  namespace binary
  {
    template <typename T>
    void
    put(std::ostream &out, const T &x)
    {
      out.write(reinterpret_cast<const char *>(&x), sizeof(T));
    }

    template <typename T>
    void
    get(std::istream &in, T &x)
    {
      in.read(reinterpret_cast<char *>(&x), sizeof(T));
    }
  } // namespace binary
} // namespace hybeam
