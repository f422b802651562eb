#pragma once
// A study file's "slurm" object: the resources `loom study --backend slurm` asks for, one
// `#SBATCH` line each in the job script (docs/STUDIES.md lists the keys and defaults).
#include <cctype>
#include <string>
#include <vector>

#include "loom/core/params_io.hpp"

namespace loom::experiments {

struct SlurmSpec {
  std::string job_name;            // "" : loom-<study file stem>
  std::string partition;           // "" : the cluster's default partition
  std::string account;             // "" : the user's default account
  std::string time = "01:00:00";   // per run: minutes, M:S, H:M:S, D-H, D-H:M or D-H:M:S
  int cpus_per_task = 1;
  std::string mem = "2G";          // per run: a number with an optional K/M/G/T suffix; "" : none asked
  std::vector<std::string> extra;  // further sbatch options, one #SBATCH line each ("--qos=short")
};

// Slurm's time limit formats, and UNLIMITED / INFINITE.
inline bool slurm_time_ok(const std::string& t) {
  if (t == "UNLIMITED" || t == "INFINITE") return true;
  std::size_t i = 0, fields = 0;
  bool days = false, digits = false;
  for (; i <= t.size(); ++i) {
    const char c = i < t.size() ? t[i] : ':';
    if (std::isdigit(static_cast<unsigned char>(c))) {
      digits = true;
      continue;
    }
    if (!digits || (c != ':' && c != '-') || (c == '-' && (days || fields > 0))) return false;
    if (c == '-') days = true;
    else ++fields;
    digits = false;
  }
  return fields >= 1 && fields <= 3;
}
inline bool slurm_mem_ok(const std::string& m) {
  if (m.empty()) return true;
  std::size_t n = 0;
  while (n < m.size() && std::isdigit(static_cast<unsigned char>(m[n]))) ++n;
  return n > 0 && (n == m.size() || (n + 1 == m.size() && std::string("KMGTkmgt").find(m[n]) != std::string::npos));
}
// A name on an #SBATCH line: letters, digits and _ . - , + @ (no blanks, quotes or newlines).
inline bool slurm_name_ok(const std::string& s) {
  for (char c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && std::string("_.-,+@").find(c) == std::string::npos) return false;
  return true;
}
// An extra option: starts with '-', one line of printable characters.
inline bool slurm_extra_ok(const std::vector<std::string>& extra) {
  for (const auto& e : extra) {
    if (e.size() < 2 || e[0] != '-') return false;
    for (char c : e)
      if (!std::isprint(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

template <class V>
void visit(V& v, SlurmSpec& s) {
  v.field("job_name", s.job_name, "job name (default loom-<study file stem>)");
  v.field("partition", s.partition, "partition (default: the cluster's default)");
  v.field("account", s.account, "account to charge (default: the user's default)");
  v.field("time", s.time, "time limit per run (minutes, H:M:S, D-H:M:S, ...)");
  v.field("cpus_per_task", s.cpus_per_task, core::Range::closed(1, 4096), "", "CPUs per run");
  v.field("mem", s.mem, "memory per run (e.g. 2G; \"\": none asked)");
  v.field("extra", s.extra, "further sbatch options, one #SBATCH line each");
  v.check(!V::reading || slurm_time_ok(s.time), "time",
          "'" + s.time + "' is no Slurm time limit (minutes, M:S, H:M:S, D-H, D-H:M, D-H:M:S or UNLIMITED)");
  v.check(!V::reading || slurm_mem_ok(s.mem), "mem", "'" + s.mem + "' is no Slurm memory size (a number, then K, M, G or T)");
  v.check(!V::reading || slurm_name_ok(s.job_name), "job_name", "may hold only letters, digits and _ . - , + @");
  v.check(!V::reading || slurm_name_ok(s.partition), "partition", "may hold only letters, digits and _ . - , + @");
  v.check(!V::reading || slurm_name_ok(s.account), "account", "may hold only letters, digits and _ . - , + @");
  v.check(!V::reading || slurm_extra_ok(s.extra), "extra", "each entry must be one sbatch option starting with '-', on one line");
}

}  // namespace loom::experiments
