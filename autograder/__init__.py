"""autograder (being written)"""
