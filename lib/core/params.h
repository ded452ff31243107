// A plugin's parameter table, read the pbrt-v4 way: each plugin asks for what
// it needs with its default right there, and afterwards any key nobody asked
// for is an error naming the key, the table, its file:line and the known keys.
// Typos in scene files are caught, never silently ignored. The same queries,
// made against an empty table, document each plugin's parameters.
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <toml++/toml.h>


namespace vf {

struct ParamInfo {
  std::string key, type, defaultValue, help;
  std::string range;  // "1..100000" for bounded numbers, else ""
};

class Params {
 public:
  // `table` may be null (an empty table). `where` names the table for
  // messages, e.g. "swarm \"skin\" script step 2 (DistributeFloaters)".
  Params(const toml::table* table, std::string file, std::string where);

  double getDouble(const std::string& key, double def, const std::string& help = "");
  int64_t getInt(const std::string& key, int64_t def, const std::string& help = "");
  // Bounded numbers: a value outside min..max fails naming the range, which
  // `volumeflies list` shows. Every count parameter is bounded so no scene
  // can ask for an unbounded loop or allocation.
  int64_t getInt(const std::string& key, int64_t def, int64_t min, int64_t max, const std::string& help);
  double getDouble(const std::string& key, double def, double min, double max, const std::string& help);
  bool getBool(const std::string& key, bool def, const std::string& help = "");
  std::string getString(const std::string& key, const std::string& def, const std::string& help = "");
  // A number (raw units) or a string with a unit; see IsoValue::parse.
  std::string getIsoText(const std::string& key, const std::string& def, const std::string& help = "");
  // A number, or a string such as "0.3 mm": the text either way. `type`
  // documents it (`volumeflies list`).
  std::string getNumberOrText(const std::string& key, const std::string& def, const std::string& type,
                              const std::string& help = "");
  // `key` as a string, or as an array of `size` numbers (returned in
  // `numbers`, the string then empty); absent: `def`.
  std::string getTextOrNumbers(const std::string& key, const std::string& def, size_t size, std::vector<double>& numbers,
                               const std::string& type, const std::string& help = "");
  bool has(const std::string& key) const;
  // Marks a key as known (documented) when the caller reads it itself.
  void declare(const std::string& key, const std::string& type, const std::string& help);

  // BadInput "file:line: <where>: <message>" pointing at key (or the table).
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;
  // Throws for any key of the table that no get*() asked for.
  void checkAllUsed() const;

  const std::vector<ParamInfo>& queried() const { return queried_; }
  const std::string& where() const { return where_; }
  std::string location(const std::string& key) const;  // "file:line"
  // "file:line: where", the prefix of this table's messages, for checks made
  // after the table is gone.
  std::string site(const std::string& key) const { return location(key) + ": " + where_; }

 private:
  const toml::node* node(const std::string& key, const std::string& type, const std::string& def,
                         const std::string& help);
  const toml::table* table_;
  std::string file_, where_;
  std::vector<ParamInfo> queried_;
};

}  // namespace vf
