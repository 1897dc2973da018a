# end-to-end tests of the facerelight command
