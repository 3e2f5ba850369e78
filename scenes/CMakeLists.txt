# Scene generators (added by the scenes work).
