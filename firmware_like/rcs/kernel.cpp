namespace traverse::rcs {}
