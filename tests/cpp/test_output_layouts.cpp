// The layouts JSON of `dryconv -layouts` (fixes/output_layouts.h) against the enums.
#include <string>

#include <gtest/gtest.h>

#include "output_layouts.h"

namespace {
namespace L = dryconv::layout;

// The names in the JSON array after `"key": [` in the object of `style`.
int names_after(const std::string &json, const std::string &style, const std::string &key)
{
  const size_t at = json.find("\"" + style + "\": {");
  if (at == std::string::npos) return -1;
  const size_t open = json.find("\"" + key + "\": [", at);
  const size_t end_of_object = json.find('}', at);
  if (open == std::string::npos || open > end_of_object) return -1;
  const size_t close = json.find(']', open);
  int quotes = 0;
  for (size_t k = open + key.size() + 4; k < close; k++) quotes += json[k] == '"';
  return quotes / 2;
}
} // namespace

TEST(OutputLayouts, EveryStyleHasOneNamePerOutput)
{
  const std::string json = L::layouts_json();
  EXPECT_EQ(names_after(json, "stress/servo", "columns"), L::stress_servo::OUT_COUNT);
  EXPECT_EQ(names_after(json, "contact/torques", "columns"), L::contact_torques::OUT_COUNT);
  EXPECT_EQ(names_after(json, "energy/budget", "columns"), L::energy_budget::O_COUNT);
  EXPECT_EQ(names_after(json, "heat/contact_conduction", "per_field"),
            L::heat_contact_conduction::PER_FIELD_COUNT);
  EXPECT_EQ(names_after(json, "heat/contact_conduction", "fields_then"),
            L::heat_contact_conduction::FIELDS_THEN_COUNT);
  EXPECT_EQ(names_after(json, "heat/fluxes", "per_field"), L::heat_fluxes::PER_FIELD_COUNT);
  EXPECT_EQ(names_after(json, "heat/fluxes", "fields_then"), L::heat_fluxes::FIELDS_THEN_COUNT);
  EXPECT_NE(json.find("\"coordination\": {\"kind\": \"compute\", \"scalar\""), std::string::npos);
}

TEST(OutputLayouts, NamesSitAtTheirEnumsPosition)
{
  EXPECT_STREQ(L::energy_budget::COLUMNS[L::energy_budget::O_WIN], "W_in");
  EXPECT_STREQ(L::energy_budget::COLUMNS[L::energy_budget::O_RESIDUAL], "residual");
  EXPECT_STREQ(L::contact_torques::COLUMNS[L::contact_torques::OUT_STORED], "stored");
  EXPECT_STREQ(L::stress_servo::COLUMNS[L::stress_servo::OUT_SIGMA_YY], "sigma_yy");
  EXPECT_STREQ(L::heat_fluxes::PER_FIELD[L::heat_fluxes::Q_COND], "q_cond");
  EXPECT_STREQ(L::heat_contact_conduction::FIELDS_THEN[L::heat_contact_conduction::ADVECTED],
               "advected");
}
