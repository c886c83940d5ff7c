#include <hybeam/core/exceptions.h>
#include <hybeam/io/hdf5_table.h>
#include <hybeam/io/safe_file.h>

#include "hdf5_helpers.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <type_traits>

namespace hybeam
{
  namespace hdf5
  {
    bool
    write_string_attribute(const hid_t object, const std::string &name, const std::string &value)
    {
      const std::string v    = value.empty() ? " " : value;
      const hid_t       type = H5Tcopy(H5T_C_S1);
      H5Tset_size(type, v.size());
      const hid_t space = H5Screate(H5S_SCALAR);
      const hid_t attr  = H5Acreate2(object, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
      const bool  ok    = attr >= 0 && H5Awrite(attr, type, v.c_str()) >= 0;
      if (attr >= 0)
        H5Aclose(attr);
      H5Sclose(space);
      H5Tclose(type);
      return ok;
    }

    std::string
    fixed_length_strings(const std::vector<std::string> &values, hid_t &type)
    {
      std::size_t width = 1;
      for (const auto &v : values)
        width = std::max(width, v.size());
      std::string data(values.size() * width, '\0');
      for (std::size_t i = 0; i < values.size(); ++i)
        data.replace(i * width, values[i].size(), values[i]);
      type = H5Tcopy(H5T_C_S1);
      H5Tset_size(type, width);
      H5Tset_strpad(type, H5T_STR_NULLPAD);
      return data;
    }

    bool
    write_string_list_attribute(const hid_t                     object,
                                const std::string              &name,
                                const std::vector<std::string> &values)
    {
      hid_t             type = -1;
      const std::string data =
        fixed_length_strings(values.empty() ? std::vector<std::string>{" "} : values, type);
      const hsize_t dims  = std::max<std::size_t>(1, values.size());
      const hid_t   space = H5Screate_simple(1, &dims, nullptr);
      const hid_t   attr  = H5Acreate2(object, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
      const bool    ok    = attr >= 0 && H5Awrite(attr, type, data.data()) >= 0;
      if (attr >= 0)
        H5Aclose(attr);
      H5Sclose(space);
      H5Tclose(type);
      return ok;
    }
  } // namespace hdf5

  void
  Hdf5Table::add_column(const std::string         &name,
                        const std::vector<double> &values,
                        const std::string         &unit,
                        const std::string         &description)
  {
    columns.push_back({name, unit, description, values});
  }

  void
  Hdf5Table::add_column(const std::string      &name,
                        const std::vector<int> &values,
                        const std::string      &unit,
                        const std::string      &description)
  {
    columns.push_back({name, unit, description, values});
  }

  void
  Hdf5Table::add_column(const std::string              &name,
                        const std::vector<std::string> &values,
                        const std::string              &unit,
                        const std::string              &description)
  {
    columns.push_back({name, unit, description, values});
  }

  void
  Hdf5Table::set_attribute(const std::string &name, const long long value)
  {
    attributes.push_back({name, value});
  }

  void
  Hdf5Table::set_attribute(const std::string &name, const std::string &value)
  {
    attributes.push_back({name, value});
  }

  void
  Hdf5Table::set_attribute(const std::string &name, const double value)
  {
    attributes.push_back({name, value});
  }

  namespace
  {
    // The open temporary file; closed (and removed unless kept) on every way out.
    struct TemporaryFile
    {
      std::string tmp;
      hid_t       id   = -1;
      bool        keep = false;
      ~TemporaryFile()
      {
        if (id >= 0)
          H5Fclose(id);
        if (!keep)
          std::remove(tmp.c_str());
      }
    };

    template <typename T>
    bool
    write_dataset(const hid_t           file,
                  const std::string    &name,
                  const std::vector<T> &data,
                  const std::string    &unit,
                  const std::string    &description)
    {
      // Text: one fixed-length string type as long as the longest entry.
      std::string text;
      hid_t       type = std::is_same_v<T, double> ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT;
      if constexpr (std::is_same_v<T, std::string>)
        text = hdf5::fixed_length_strings(data, type);
      const void *buffer = nullptr;
      if constexpr (std::is_same_v<T, std::string>)
        buffer = text.data();
      else
        buffer = data.data();
      const hsize_t n     = data.size();
      const hid_t   space = H5Screate_simple(1, &n, nullptr);
      const hid_t   d =
        H5Dcreate2(file, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      H5Sclose(space);
      bool ok = d >= 0;
      if (ok)
        {
          ok = (n == 0 || H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer) >= 0) &&
               hdf5::write_string_attribute(d, "unit", hdf5::unit_text(unit)) &&
               hdf5::write_string_attribute(d, "description", description);
          H5Dclose(d);
        }
      if constexpr (std::is_same_v<T, std::string>)
        H5Tclose(type);
      return ok;
    }

    bool
    write_integer_attribute(const hid_t object, const std::string &name, const long long value)
    {
      const hid_t space = H5Screate(H5S_SCALAR);
      const hid_t attr =
        H5Acreate2(object, name.c_str(), H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT);
      const bool ok = attr >= 0 && H5Awrite(attr, H5T_NATIVE_LLONG, &value) >= 0;
      if (attr >= 0)
        H5Aclose(attr);
      H5Sclose(space);
      return ok;
    }

    bool
    write_double_attribute(const hid_t object, const std::string &name, const double value)
    {
      const hid_t space = H5Screate(H5S_SCALAR);
      const hid_t attr =
        H5Acreate2(object, name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT);
      const bool ok = attr >= 0 && H5Awrite(attr, H5T_NATIVE_DOUBLE, &value) >= 0;
      if (attr >= 0)
        H5Aclose(attr);
      H5Sclose(space);
      return ok;
    }
  } // namespace

  void
  Hdf5Table::write(const std::string &file_name) const
  {
    auto check = [&](const bool ok, const std::string &what) {
      HYBEAM_CHECK_INPUT(ok, "writing '", file_name, "' failed (", what, "; disk full?).");
    };
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    TemporaryFile f;
    // Created exclusively under a fresh temporary name (never through a
    // link), then renamed into place.
    f.tmp = safe_file::temporary_name(file_name);
    f.id  = H5Fcreate(f.tmp.c_str(), H5F_ACC_EXCL, H5P_DEFAULT, H5P_DEFAULT);
    HYBEAM_CHECK_INPUT(f.id >= 0, "cannot create '", f.tmp, "'.");
    for (const auto &c : columns)
      {
        check(std::visit(
                [&](const auto &v) {
                  return write_dataset(f.id, c.name, v, c.unit, c.description);
                },
                c.values),
              "dataset " + c.name);
      }
    for (const auto &a : attributes)
      {
        const bool ok =
          std::holds_alternative<std::string>(a.value) ?
            hdf5::write_string_attribute(f.id, a.name, std::get<std::string>(a.value)) :
          std::holds_alternative<double>(a.value) ?
            write_double_attribute(f.id, a.name, std::get<double>(a.value)) :
            write_integer_attribute(f.id, a.name, std::get<long long>(a.value));
        check(ok, "attribute " + a.name);
      }
    const herr_t closed = H5Fclose(f.id);
    f.id                = -1;
    check(closed >= 0, "close");
    f.keep = true;
    safe_file::rename_into_place(f.tmp, file_name);
  }
} // namespace hybeam
