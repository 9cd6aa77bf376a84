#ifndef CBPGO_IO_JSON_WRITER_H_
#define CBPGO_IO_JSON_WRITER_H_

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

namespace cbpgo {

// A minimal streaming JSON writer for the tools' summaries (no dependency for
// a few dozen numbers). Keys and values are written in call order:
//
//   JsonWriter json;
//   json.BeginObject();
//   json.Key("nu").Int(20);
//   json.Key("seconds").BeginObject().Key("total").Double(0.1).EndObject();
//   json.EndObject();
//   WriteFileAtomically(path, json.str(), &error);
//
// Non-finite doubles are written as null: JSON has no NaN or Inf.
class JsonWriter {
 public:
  JsonWriter& BeginObject();
  JsonWriter& EndObject();
  JsonWriter& BeginArray();
  JsonWriter& EndArray();
  JsonWriter& Key(const std::string& key);
  JsonWriter& String(const std::string& value);
  JsonWriter& Int(int64_t value);
  JsonWriter& Double(double value);
  JsonWriter& Bool(bool value);
  JsonWriter& Null();

  // The document so far; complete once every Begin has its End.
  std::string str() const { return out_.str(); }

 private:
  void BeforeValue();
  void WriteQuoted(const std::string& value);

  std::ostringstream out_;
  // One entry per open container: true once it holds an element.
  std::vector<bool> has_element_;
  bool after_key_ = false;
};

}  // namespace cbpgo

#endif  // CBPGO_IO_JSON_WRITER_H_
