#include "output_layouts.h"

#include <sstream>

namespace dryconv {
namespace layout {

namespace {

// Our names are plain identifiers: no character needs escaping in JSON.
template <size_t N>
void write_names(std::ostringstream &out, const char *const (&names)[N])
{
  out << "[";
  for (size_t k = 0; k < N; k++) out << (k ? ", " : "") << '"' << names[k] << '"';
  out << "]";
}

template <size_t N>
void columns(std::ostringstream &out, const char *style, const char *kind,
             const char *const (&names)[N])
{
  out << "    \"" << style << "\": {\"kind\": \"" << kind << "\", \"columns\": ";
  write_names(out, names);
  out << "}";
}

template <size_t N, size_t M>
void per_field(std::ostringstream &out, const char *style, const char *kind,
               const char *const (&fields)[N], const char *const (&then)[M])
{
  out << "    \"" << style << "\": {\"kind\": \"" << kind << "\", \"per_field\": ";
  write_names(out, fields);
  out << ", \"fields_then\": ";
  write_names(out, then);
  out << "}";
}

} // namespace

std::string layouts_json()
{
  std::ostringstream out;
  out << "{\n  \"schema_version\": " << SCHEMA_VERSION << ",\n  \"styles\": {\n";
  columns(out, "stress/servo", "fix", stress_servo::COLUMNS);
  out << ",\n";
  columns(out, "contact/torques", "fix", contact_torques::COLUMNS);
  out << ",\n";
  columns(out, "energy/budget", "fix", energy_budget::COLUMNS);
  out << ",\n";
  per_field(out, "heat/contact_conduction", "fix", heat_contact_conduction::PER_FIELD,
            heat_contact_conduction::FIELDS_THEN);
  out << ",\n";
  per_field(out, "heat/fluxes", "compute", heat_fluxes::PER_FIELD, heat_fluxes::FIELDS_THEN);
  out << ",\n";
  columns(out, "displacement/y", "fix", displacement_y::COLUMNS);
  out << ",\n";
  out << "    \"coordination\": {\"kind\": \"compute\", \"scalar\": \"" << coordination::SCALAR
      << "\"}\n";
  out << "  }\n}\n";
  return out.str();
}

} // namespace layout
} // namespace dryconv
