// qs decode FILE OUT.raw: the dense volume (and its sidecar).
#include <iostream>

#include "cli.h"

namespace qs::cli {

void registerDecode(CLI::App& app) {
    struct Args {
        std::string file, out;
        unsigned threads = 0;
    };
    auto a = std::make_shared<Args>();
    CLI::App* cmd = app.add_subcommand("decode", "Decode a .qs file to a dense raw volume (+ .raw.json sidecar)");
    cmd->add_option("FILE", a->file, "A .qs file")->required();
    cmd->add_option("OUT", a->out, "Output raw file")->required();
    addThreads(cmd, a->threads);
    cmd->callback([a] {
        QuadStack q = openQuadStack(a->file);
        Volume v = unwrap(q.decode(a->threads));
        check(convert::writeRaw(a->out, v.view()));
        convert::RawSidecar sc;
        sc.desc = v.desc();
        sc.attributes = q.attributes();
        check(convert::writeSidecar(a->out + ".json", sc));
        std::cout << "wrote " << a->out << " (" << humanBytes(v.byteSize()) << ") and " << a->out << ".json\n";
    });
}

}  // namespace qs::cli
