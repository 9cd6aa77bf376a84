#include "cbpgo/io/json_writer.h"

#include <limits>

#include "gtest/gtest.h"

namespace cbpgo {
namespace {

TEST(JsonWriter, NestedObjectsAndArraysGetCommasOnlyBetweenElements) {
  JsonWriter json;
  json.BeginObject();
  json.Key("a").Int(1);
  json.Key("b").BeginArray().Int(2).Int(3).BeginObject().EndObject().EndArray();
  json.Key("c").BeginObject().Key("d").Bool(true).Key("e").Null().EndObject();
  json.EndObject();
  EXPECT_EQ(json.str(), R"({"a":1,"b":[2,3,{}],"c":{"d":true,"e":null}})");
}

TEST(JsonWriter, EscapesStrings) {
  JsonWriter json;
  json.BeginArray().String("q\"b\\n\nt\t\x01").EndArray();
  EXPECT_EQ(json.str(), R"(["q\"b\\n\nt\t\u0001"])");
}

TEST(JsonWriter, DoublesRoundTripAndNonFiniteBecomeNull) {
  JsonWriter json;
  json.BeginArray()
      .Double(0.1)
      .Double(std::numeric_limits<double>::quiet_NaN())
      .Double(std::numeric_limits<double>::infinity())
      .Double(-2.5e-300)
      .EndArray();
  EXPECT_EQ(json.str(), "[0.10000000000000001,null,null,-2.5e-300]");
}

}  // namespace
}  // namespace cbpgo
