// Shared CLI front end (cli.hpp).
#include "cli.hpp"

#include <cstdio>
#include <new>

#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/memlimit.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/core/progress.hpp"

namespace pano {

Cli::Cli(std::string tool, std::string description) : app(description, tool), tool_(tool) {
  app.set_version_flag("--version", tool + " (panorelight) " + PANO_VERSION);
  app.add_flag("-q,--quiet", quiet, "No progress bars or informational messages");
  app.add_option("--threads", threads, "Worker threads (0 = all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  app.option_defaults()->always_capture_default();
  app.allow_extras(false);
}

bool Cli::progress() const {
  return !quiet && Progress::stderr_is_tty();
}

CLI::Option* Cli::add_output(std::string& dir, const std::string& help) {
  return app.add_option("-o,--output", dir, help)->required();
}

void Cli::deprecated_alias(CLI::Option* current, const std::string& old_name, std::string& var) {
  CLI::Option* old =
      app.add_option(old_name, var, "Deprecated name of " + current->get_name(false, true))
          ->group("");
  old->excludes(current);
  if (current->get_required()) {
    current->required(false);
    required_.emplace_back(current, old);
  }
  aliases_.push_back({current, old, old_name});
}

int Cli::run(int argc, char** argv, const std::function<void()>& body) {
  try {
    app.parse(argc, argv);
    for (const auto& [current, old] : required_)
      if (current->count() == 0 && old->count() == 0)
        throw CLI::RequiredError(current->get_name(false, true));
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: error: %s\nRun with --help for more information.\n", tool_.c_str(),
                 e.what());
    return int(Exit::Usage);
  }
  for (const Alias& a : aliases_)
    if (a.old->count() > 0)
      warn(a.old_name + " is deprecated: use " + a.current->get_name(false, true));
  set_threads(threads);
  install_signal_cleanup();
  keep_freed_memory();
  try {
    body();
  } catch (const Error& e) {
    if (e.file().empty())
      std::fprintf(stderr, "%s: error: %s\n", tool_.c_str(), e.what());
    else
      std::fprintf(stderr, "%s: error: %s: %s\n", tool_.c_str(), e.file().c_str(), e.what());
    return int(e.code());
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: error: out of memory\n", tool_.c_str());
    return int(Exit::IO);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", tool_.c_str(), e.what());
    return int(Exit::BadInput);
  }
  return 0;
}

void Cli::warn(const std::string& msg) const {
  if (!quiet) std::fprintf(stderr, "%s: warning: %s\n", tool_.c_str(), msg.c_str());
}

void Cli::info(const std::string& msg) const {
  if (!quiet) std::fprintf(stderr, "%s: %s\n", tool_.c_str(), msg.c_str());
}

}  // namespace pano
