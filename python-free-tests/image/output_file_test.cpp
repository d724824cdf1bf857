// OutputFile: checked writes, the size check, the stream adaptor's seeks, the registry that a
// signal handler empties, and the sweep of stale temporary files.

#include "image/output_file.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <ostream>

#include "cli_util.hpp"
#include "image/image_io.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;
using texgraph::OutputFile;
using texgraph::OutputFileBuf;
using texgraph::test::read_file;

namespace {

size_t temporaries_in(const fs::path& dir) {
    size_t n = 0;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().filename().string().find(".tmp-") != std::string::npos) ++n;
    return n;
}

}  // namespace

TEST(OutputFile, WritesSeeksAndReadsBackThroughTheStreamAdaptor) {
    const fs::path dir = texgraph::test::temp_dir();
    OutputFile f;
    ASSERT_TRUE(f.create_for((dir / "a.bin").string())) << f.error();
    EXPECT_EQ(f.path().rfind((dir / ".a.bin.tmp-").string(), 0), 0u) << f.path();
    {
        OutputFileBuf buf(f);
        std::ostream os(&buf);
        os << "0123456789";
        const auto at = os.tellp();
        EXPECT_EQ(at, std::streampos(10));
        os.seekp(2);
        os << "ab";
        os.seekp(0, std::ios::end);
        os << std::string(100000, 'x');  // past the buffer
        os.flush();
        EXPECT_TRUE(os.good());
    }
    char back[4] = {};
    EXPECT_EQ(f.read_at(back, 4, 0), 4);
    EXPECT_EQ(std::string(back, 4), "01ab");
    EXPECT_EQ(f.size(), 100010u);
    const std::string tmp = f.path();
    ASSERT_TRUE(f.finish()) << f.error();
    EXPECT_EQ(read_file(tmp), "01ab456789" + std::string(100000, 'x'));
}

TEST(OutputFile, AnUnfinishedFileIsRemoved) {
    const fs::path dir = texgraph::test::temp_dir();
    {
        OutputFile f;
        ASSERT_TRUE(f.create_for((dir / "a.bin").string()));
        ASSERT_TRUE(f.write("abc", 3));
        EXPECT_EQ(temporaries_in(dir), 1u);
    }
    EXPECT_EQ(temporaries_in(dir), 0u);
}

TEST(OutputFile, AFileThatChangedSizeOnDiskFailsFinish) {
    const fs::path dir = texgraph::test::temp_dir();
    OutputFile f;
    ASSERT_TRUE(f.create_for((dir / "a.bin").string()));
    ASSERT_TRUE(f.write("abcdef", 6));
    fs::resize_file(f.path(), 3);  // as a file system that lost the end of the data would
    EXPECT_FALSE(f.finish());
    EXPECT_EQ(f.error(), "the file on disk holds 3 bytes where 6 were written");
}

TEST(OutputFile, AWritePastTheFileSizeLimitKeepsTheReason) {
    const fs::path dir = texgraph::test::temp_dir();
    rlimit old{};
    ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
    const auto previous = std::signal(SIGXFSZ, SIG_IGN);
    rlimit small = old;
    small.rlim_cur = 4096;
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
    OutputFile f;
    const bool created = f.create_for((dir / "a.bin").string());
    const std::string big(10000, 'x');
    const bool wrote = created && f.write(big.data(), big.size());
    setrlimit(RLIMIT_FSIZE, &old);
    std::signal(SIGXFSZ, previous);
    ASSERT_TRUE(created);
    EXPECT_FALSE(wrote);
    EXPECT_EQ(f.error(), "file too large");
    EXPECT_FALSE(f.write("y", 1));  // the first failure sticks
    EXPECT_FALSE(f.finish());
    EXPECT_EQ(f.error(), "file too large");
}

TEST(OutputFile, RemoveTemporariesNowDeletesEveryRegisteredFile) {
    const fs::path dir = texgraph::test::temp_dir();
    std::vector<std::unique_ptr<OutputFile>> files;
    for (int i = 0; i < 70; ++i) {  // more than one block of the registry
        files.push_back(std::make_unique<OutputFile>());
        ASSERT_TRUE(files.back()->create_for((dir / ("f" + std::to_string(i))).string()));
    }
    EXPECT_EQ(temporaries_in(dir), 70u);
    texgraph::remove_temporaries_now();
    EXPECT_EQ(temporaries_in(dir), 0u);
}

TEST(OutputFile, ACommittedFileLeavesTheRegistry) {
    const fs::path dir = texgraph::test::temp_dir();
    {
        texgraph::WriteTransaction t;
        std::string error;
        ASSERT_TRUE(t.write_text("kept\n", (dir / "a.txt").string(), error)) << error;
        ASSERT_TRUE(t.commit(error)) << error;
    }
    texgraph::remove_temporaries_now();  // must not remove a renamed file's new name or anything else
    EXPECT_EQ(read_file(dir / "a.txt"), "kept\n");
}
