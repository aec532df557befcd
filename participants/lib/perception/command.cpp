#include "participants/lib/perception/command.hpp"

#include "participants/lib/perception/colors.hpp"

#include <algorithm>
#include <cctype>
#include <set>
#include <sstream>

namespace vlrr::perception {

namespace {

using Words = std::vector<std::string>;

enum class Role { Target, Obstacle };

struct Verb {
  Words words;
  Role role;
};

// Longer phrases first so that "fly around" wins over nothing and "do not hit" over "hit".
const std::vector<Verb>& verbs() {
  static const std::vector<Verb> v = [] {
    std::vector<Verb> out;
    const auto add = [&](const std::string& s, Role r) {
      Verb vb{{}, r};
      std::istringstream in(s);
      for (std::string w; in >> w;) vb.words.push_back(w);
      out.push_back(vb);
    };
    for (const char* s : {"fly around", "fly to", "fly over", "fly above", "fly through", "fly by", "fly past",
                          "fly towards", "fly toward", "go to", "go over", "go around", "head to", "head for",
                          "move to", "navigate to", "hover over", "hover above", "pass over", "pass through",
                          "circle", "visit", "inspect", "check", "reach", "survey", "approach", "locate", "find",
                          "examine", "overfly"})
      add(s, Role::Target);
    for (const char* s : {"avoid", "stay clear of", "stay away from", "keep clear of", "keep away from",
                          "steer clear of", "keep off", "do not hit", "do not touch", "do not crash into",
                          "do not fly into", "do not collide with", "do not bump into", "never hit", "never touch",
                          "dodge", "watch out for", "beware of"})
      add(s, Role::Obstacle);
    std::stable_sort(out.begin(), out.end(), [](const Verb& a, const Verb& b) { return a.words.size() > b.words.size(); });
    return out;
  }();
  return v;
}

const std::set<std::string>& stop_words() {
  static const std::set<std::string> s = {
      "the", "a", "an", "each", "every", "all", "of", "on", "with", "marked", "then", "also", "please", "that",
      "which", "are", "is", "any", "both", "those", "these", "one", "two", "three", "four", "five", "six",
      "several", "many", "some", "in", "at", "from", "by", "near", "top", "drawn", "painted", "bearing", "having",
      "has", "have", "carrying", "showing", "and", "or", "plus", "as", "well", "there", "here", "you", "drone",
      "should", "must", "can", "carefully", "quickly", "safely", "first", "next", "finally", "afterwards", "after",
      "make", "sure", "to", "over", "around", "standing", "placed", "lying", "on", "big", "small", "large",
      "little", "other", "same", "way", "while", "always", "them", "their", "its", "it", "they", "theirs",
      "point", "points", "sign", "symbol", "mark", "marks", "marking", "markings", "letter", "position",
      "positions", "location", "locations", "for", "between"};
  return s;
}

const std::set<std::string>& pronouns() {
  static const std::set<std::string> s = {"them", "their", "its", "it", "they", "theirs", "those", "these"};
  return s;
}

std::string object_noun(const std::string& w) {
  static const std::set<std::string> box = {"box", "boxes", "crate", "crates", "cube", "cubes", "package",
                                            "packages", "block", "blocks", "carton", "cartons"};
  static const std::set<std::string> obj = {"object", "objects", "item", "items", "thing", "things", "target",
                                            "targets"};
  static const std::set<std::string> tri = {"tripod", "tripods", "stand", "stands", "tripod-stand",
                                            "tripod-stands", "pole", "poles"};
  if (box.count(w)) return "box";
  if (obj.count(w)) return "object";
  if (tri.count(w)) return "tripod";
  return "";
}

bool marking_word(const std::string& w) {
  return w == "x" || w == "xs" || w == "x's" || w == "cross" || w == "crosses" || w == "x-mark" || w == "x-marks" ||
         w == "x-marked";
}
bool center_word(const std::string& w) {
  return w == "center" || w == "centers" || w == "middle" || w == "middles" || w == "crossing" || w == "crossings" ||
         w == "intersection" || w == "intersections";
}
bool feet_word(const std::string& w) {
  return w == "leg" || w == "legs" || w == "foot" || w == "feet" || w == "base" || w == "bases";
}

Words tokenize(const std::string& text, std::vector<bool>& sentence_start) {
  std::string s;
  for (char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    s += static_cast<char>(std::tolower(c));
  }
  // Typographic apostrophe (UTF-8 U+2019) to ASCII.
  for (std::size_t p; (p = s.find("\xe2\x80\x99")) != std::string::npos;) s.replace(p, 3, "'");
  Words out;
  sentence_start.clear();
  std::string cur;
  bool next_starts = true;
  const auto flush = [&] {
    if (cur.empty()) return;
    std::string w = cur;
    cur.clear();
    if (w == "centre" || w == "centres") w = w == "centre" ? "center" : "centers";
    if (w == "gray") w = "grey";
    if (w == "don't" || w == "dont" || w == "do't") {
      out.push_back("do");
      sentence_start.push_back(next_starts);
      next_starts = false;
      w = "not";
    } else if (w == "never") {
      w = "never";
    }
    if (w.size() > 2 && w.compare(w.size() - 2, 2, "'s") == 0 && w != "x's") w = w.substr(0, w.size() - 2);
    out.push_back(w);
    sentence_start.push_back(next_starts);
    next_starts = false;
  };
  for (char ch : s) {
    if (std::isalnum(static_cast<unsigned char>(ch)) || ch == '\'' || ch == '-') {
      cur += ch;
    } else {
      flush();
      if (ch == '.' || ch == ';' || ch == '!' || ch == '?' || ch == ':') next_starts = true;
      if (ch == ',') {
        out.push_back(",");
        sentence_start.push_back(false);
      }
    }
  }
  flush();
  return out;
}

struct Clause {
  Role role;
  std::string verb;
  Words words;
};

std::string join(const Words& w, std::size_t from = 0, std::size_t to = std::string::npos) {
  std::string s;
  for (std::size_t i = from; i < std::min(to, w.size()); ++i) {
    if (w[i] == ",") continue;
    s += (s.empty() ? "" : " ") + w[i];
  }
  return s;
}

std::string list_of(const std::vector<ObjectDescription>& v) {
  std::string s;
  for (const auto& d : v) s += (s.empty() ? "" : "; ") + describe(d);
  return "[" + s + "]";
}

}  // namespace

std::string describe(const ObjectDescription& d) {
  std::string s = d.color.empty() ? "" : d.color + " ";
  s += d.object.empty() ? "object" : d.object;
  if (!d.marking.empty()) s += " with " + std::string(d.marking == "x" ? "X" : d.marking);
  s += " -> " + d.point;
  return s;
}

TaskSpec interpret_command(const std::string& sentence) {
  std::vector<bool> starts;
  const Words w = tokenize(sentence, starts);
  if (w.empty()) throw CommandError("empty command: say what to visit (e.g. 'visit the X on yellow boxes') and what to avoid");

  // Clauses: each begins at a verb phrase.
  std::vector<Clause> clauses;
  Words leading;  // words before the first verb
  std::vector<std::string> not_understood;
  for (std::size_t i = 0; i < w.size();) {
    const Verb* found = nullptr;
    for (const auto& v : verbs()) {
      if (i + v.words.size() > w.size()) continue;
      if (std::equal(v.words.begin(), v.words.end(), w.begin() + static_cast<long>(i))) {
        found = &v;
        break;
      }
    }
    if (found) {
      clauses.push_back({found->role, join(found->words), {}});
      i += found->words.size();
      continue;
    }
    if (starts[i] && !clauses.empty() && !clauses.back().words.empty()) clauses.back().words.push_back(",");
    (clauses.empty() ? leading : clauses.back().words).push_back(w[i]);
    ++i;
  }
  for (const auto& x : leading)
    if (x != "," && !stop_words().count(x) && x != "do" && x != "not") not_understood.push_back(x);
  if (!not_understood.empty() && clauses.empty())
    throw CommandError("cannot map the command: no action found (visit / go to / fly over / inspect / check; avoid / "
                       "stay clear of / don't hit); not understood: '" + join(not_understood) + "'");

  TaskSpec task;
  const auto add_unique = [](std::vector<ObjectDescription>& v, const ObjectDescription& d) {
    for (const auto& e : v)
      if (e == d) return;
    v.push_back(d);
  };
  for (const auto& cl : clauses) {
    auto& list = cl.role == Role::Target ? task.targets : task.obstacles;
    // Phrases split on "and", "or" and commas.
    std::vector<Words> phrases(1);
    for (const auto& x : cl.words) {
      if (x == "," || x == "and" || x == "or" || x == "plus") {
        if (!phrases.back().empty()) phrases.emplace_back();
      } else {
        phrases.back().push_back(x);
      }
    }
    bool clause_has_object = false;
    for (const auto& ph : phrases) {
      if (ph.empty()) continue;
      ObjectDescription d;
      bool center = false, feet = false, pronoun = false;
      Words unknown;
      for (const auto& x : ph) {
        if (is_color_name(x)) {
          if (d.color.empty()) d.color = canonical_color(x);
        } else if (!object_noun(x).empty()) {
          const std::string o = object_noun(x);
          if (d.object.empty() || o == "tripod") d.object = o;
        } else if (marking_word(x)) {
          d.marking = "x";
        } else if (center_word(x)) {
          center = true;
        } else if (feet_word(x)) {
          feet = true;
        } else if (pronouns().count(x)) {
          pronoun = true;
        } else if (!stop_words().count(x)) {
          unknown.push_back(x);
        }
      }
      d.phrase = join(ph);
      const bool has_thing = !d.object.empty() || !d.marking.empty() || !d.color.empty();
      if (!has_thing && pronoun && (center || feet)) {
        // "avoid their legs", "the center of it": refines the previous description.
        auto& ref = list.empty() ? (cl.role == Role::Target ? task.obstacles : task.targets) : list;
        if (list.empty() && !ref.empty()) add_unique(list, ref.back());
        if (!list.empty()) {
          if (feet && list.back().object == "tripod") list.back().point = kPointFeetCenter;
          if (center && !list.back().marking.empty()) list.back().point = kPointXCenter;
          clause_has_object = true;
          continue;
        }
      }
      if (!has_thing && !pronoun) {
        if (!unknown.empty()) not_understood.push_back(join(unknown) + " (after '" + cl.verb + "')");
        continue;
      }
      if (!has_thing && pronoun) {
        // "inspect them": the previous description of this role.
        if (!list.empty()) clause_has_object = true;
        continue;
      }
      if (d.object.empty() && !unknown.empty()) {
        not_understood.push_back(join(unknown) + " (after '" + cl.verb + "')");
        continue;
      }
      if (d.object.empty()) d.object = feet ? "tripod" : "object";
      if (d.object == "tripod") {
        d.point = kPointFeetCenter;
        d.marking.clear();
      } else if (!d.marking.empty()) {
        d.point = kPointXCenter;
      } else {
        d.point = kPointCenter;
      }
      if (pronoun && d.color.empty() && d.object == "object" && !list.empty()) {
        // "the X on each of them": same objects as before.
        if (!d.marking.empty() && list.back().marking.empty()) {
          list.back().marking = d.marking;
          list.back().point = kPointXCenter;
        }
        clause_has_object = true;
        continue;
      }
      add_unique(list, d);
      clause_has_object = true;
    }
    if (!clause_has_object) {
      if (std::find_if(not_understood.begin(), not_understood.end(),
                       [&](const std::string& s) { return s.find("'" + cl.verb + "'") != std::string::npos; }) ==
          not_understood.end())
        not_understood.push_back("nothing to " + cl.verb);
    }
  }
  if (!not_understood.empty() || task.targets.empty()) {
    std::string msg = "cannot map the command: understood targets " + list_of(task.targets) + ", obstacles " +
                      list_of(task.obstacles) + "; ";
    if (!not_understood.empty()) {
      msg += "not understood: ";
      for (std::size_t i = 0; i < not_understood.size(); ++i) msg += (i ? ", '" : "'") + not_understood[i] + "'";
    } else {
      msg += "no target to visit (say e.g. 'visit the X on the yellow boxes')";
    }
    throw CommandError(msg);
  }
  return task;
}

nlohmann::json task_to_json(const TaskSpec& task) {
  const auto one = [](const ObjectDescription& d) {
    return nlohmann::json{{"color", d.color}, {"object", d.object}, {"marking", d.marking}, {"point", d.point}};
  };
  nlohmann::json j{{"targets", nlohmann::json::array()}, {"obstacles", nlohmann::json::array()}};
  for (const auto& d : task.targets) j["targets"].push_back(one(d));
  for (const auto& d : task.obstacles) j["obstacles"].push_back(one(d));
  return j;
}

TaskSpec task_from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw CommandError("task JSON: expected an object {targets: [...], obstacles: [...]}");
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "targets" && it.key() != "obstacles") throw CommandError("task JSON: unknown key '" + it.key() + "'");
  TaskSpec t;
  const auto list = [&](const char* key, std::vector<ObjectDescription>& out, bool required) {
    if (!j.contains(key)) {
      if (required) throw CommandError(std::string("task JSON: missing '") + key + "'");
      return;
    }
    const auto& a = j.at(key);
    if (!a.is_array()) throw CommandError(std::string("task JSON: '") + key + "' must be a list");
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string at = std::string(key) + "[" + std::to_string(i) + "]";
      const auto& e = a[i];
      if (!e.is_object()) throw CommandError("task JSON: " + at + " must be an object");
      ObjectDescription d;
      for (auto it = e.begin(); it != e.end(); ++it) {
        if (!it.value().is_string() && !it.value().is_null())
          throw CommandError("task JSON: " + at + "." + it.key() + " must be a string");
        const std::string v = it.value().is_null() ? "" : it.value().get<std::string>();
        std::string lv;
        for (char c : v) lv += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        if (it.key() == "color" || it.key() == "colour") d.color = canonical_color(lv);
        else if (it.key() == "object") d.object = object_noun(lv).empty() ? lv : object_noun(lv);
        else if (it.key() == "marking") d.marking = marking_word(lv) ? "x" : lv;
        else if (it.key() == "point") d.point = lv;
        else if (it.key() == "label" || it.key() == "phrase") d.phrase = v;
        else throw CommandError("task JSON: " + at + ": unknown key '" + it.key() + "'");
      }
      if (!d.color.empty() && !is_color_name(d.color))
        throw CommandError("task JSON: " + at + ".color: unknown colour '" + d.color + "'");
      if (d.object != "box" && d.object != "object" && d.object != "tripod")
        throw CommandError("task JSON: " + at + ".object must be box, object or tripod, got '" + d.object + "'");
      if (d.marking != "" && d.marking != "x")
        throw CommandError("task JSON: " + at + ".marking must be 'x' or empty, got '" + d.marking + "'");
      if (d.point.empty()) d.point = d.object == "tripod" ? kPointFeetCenter : (d.marking == "x" ? kPointXCenter : kPointCenter);
      if (d.point != kPointXCenter && d.point != kPointFeetCenter && d.point != kPointCenter)
        throw CommandError("task JSON: " + at + ".point must be x_center, feet_center or center, got '" + d.point + "'");
      if (d.point == kPointXCenter && d.marking != "x")
        throw CommandError("task JSON: " + at + ": point x_center needs marking 'x'");
      if (d.point == kPointFeetCenter && d.object != "tripod")
        throw CommandError("task JSON: " + at + ": point feet_center needs object 'tripod'");
      out.push_back(d);
    }
  };
  list("targets", t.targets, true);
  list("obstacles", t.obstacles, false);
  if (t.targets.empty()) throw CommandError("task JSON: no targets");
  return t;
}

}  // namespace vlrr::perception
