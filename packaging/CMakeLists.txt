# `cmake --install` lays Bead out as Debian does, and `cpack` (in the build directory) makes
# bead_<version>_amd64.deb of it and bead-dbgsym_<version>_amd64.ddeb with the debug symbols
# (docs/install.md). The binary in the package is stripped.
include(GNUInstallDirs)

install(TARGETS bead RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The dashboard as `bead serve` serves it (server/http/static_files.cpp: index.html, css/, js/,
# vendor/); the binary finds it at <prefix>/share/bead/web.
set(BEAD_WEB ${PROJECT_SOURCE_DIR}/web)
install(FILES ${BEAD_WEB}/index.html DESTINATION ${CMAKE_INSTALL_DATADIR}/bead/web)
install(DIRECTORY ${BEAD_WEB}/css ${BEAD_WEB}/js ${BEAD_WEB}/vendor
        DESTINATION ${CMAKE_INSTALL_DATADIR}/bead/web)

# /etc/bead/bead.conf: every option of `bead serve`, documented, written by the binary itself
# (`--print-config`), with the database in /var/lib/bead.
set(BEAD_CONF ${CMAKE_CURRENT_BINARY_DIR}/bead.conf)
add_custom_command(
  OUTPUT ${BEAD_CONF}
  COMMAND bead serve --print-config --db /var/lib/bead/bead.db > ${BEAD_CONF}
  DEPENDS bead
  COMMENT "bead.conf from bead serve --print-config")
add_custom_target(bead_conf ALL DEPENDS ${BEAD_CONF})
install(FILES ${BEAD_CONF} DESTINATION /etc/bead)
install(FILES bead.service DESTINATION /lib/systemd/system)

# What Debian policy asks of every package: the copyright file and a compressed changelog (a
# native package's is changelog.gz).
set(BEAD_CHANGELOG ${CMAKE_CURRENT_BINARY_DIR}/changelog.gz)
add_custom_command(
  OUTPUT ${BEAD_CHANGELOG}
  COMMAND gzip -9nc ${CMAKE_CURRENT_SOURCE_DIR}/changelog > ${BEAD_CHANGELOG}
  DEPENDS changelog)
add_custom_target(bead_changelog ALL DEPENDS ${BEAD_CHANGELOG})
install(FILES copyright ${BEAD_CHANGELOG} ${PROJECT_SOURCE_DIR}/README.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR})

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME bead)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_PACKAGE_CONTACT "Bead maintainers <bead@example.org>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "server for robot-mediated arm therapy after stroke")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "Bead runs reaching exercises (minimum jerk, up-and-over, fork, intercept) on a\n simulated HapticMaster-class haptic arm and serves a dashboard through which\n therapists set up patients and plans, run sessions live and read their records.")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "adduser")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "chromium")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${CMAKE_CURRENT_SOURCE_DIR}/postinst ${CMAKE_CURRENT_SOURCE_DIR}/prerm
    ${CMAKE_CURRENT_SOURCE_DIR}/postrm ${CMAKE_CURRENT_SOURCE_DIR}/conffiles)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
# The debug symbols go to bead-dbgsym, and CPackDeb strips the binary once it has split them
# out (CPACK_STRIP_FILES would strip them before).
set(CPACK_DEBIAN_DEBUGINFO_PACKAGE ON)
include(CPack)
