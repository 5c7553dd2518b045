// The project's one CSV writer (jobs/core/csv.hpp): RFC 4180 with CRLF, and formulas defused.
#include <gtest/gtest.h>

#include "jobs/core/csv.hpp"

namespace cablessail::jobs {
namespace {

using nlohmann::json;

TEST(Csv, FieldsAndRecords) {
  EXPECT_EQ(CsvField(nullptr), "");
  EXPECT_EQ(CsvField(2.5), "2.5");
  EXPECT_EQ(CsvField(json(3)), "3");
  EXPECT_EQ(CsvField("plain"), "plain");
  EXPECT_EQ(CsvField("a,b"), "\"a,b\"");
  EXPECT_EQ(CsvField("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(CsvField("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(CsvField("=SUM(A1)"), "'=SUM(A1)");  // CSV injection
  EXPECT_EQ(CsvField(json::array({1, 2})), "\"[1,2]\"");
  EXPECT_EQ(CsvRecord({"x", 1, nullptr}), "x,1,\r\n");
}

TEST(Csv, Tables) {
  const json t = {{"columns", {"a", "b"}}, {"rows", {{1, "x"}, {2, nullptr}}}};
  EXPECT_EQ(std::get<std::string>(TableToCsv(t)), "a,b\r\n1,x\r\n2,\r\n");
  EXPECT_EQ(std::get<std::string>(TableToCsv(json::array({1, 2}))), "value\r\n1\r\n2\r\n");
  EXPECT_TRUE(std::holds_alternative<CsvError>(TableToCsv(json(3))));
}

}  // namespace
}  // namespace cablessail::jobs
