this is not XML, it is a sentence.
