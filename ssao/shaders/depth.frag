#version 450 core
// Depth pre-pass: only depth is wanted.
void main()
{
}
